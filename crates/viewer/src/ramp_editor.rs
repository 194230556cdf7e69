//! Maya's ramp widget: the ramp drawn as a gradient with a handle under each point. Drag a
//! handle to move its point, click one to select it (its value and interpolation are edited
//! below the bar), double-click the bar to add a point there, `Delete point` removes the
//! selected one (a ramp keeps at least one).

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};
use glam::Vec3;
use nimbus_scene::ramp::{Ramp, RampEntry, RampInterp, RampValue};

/// A ramp value the widget can show and edit.
pub trait Editable: RampValue + Copy {
    /// Its colour on the bar (sRGB of the value clamped to [0, 1]).
    fn swatch(&self) -> Color32;
    /// An editor for it; true where it changed.
    fn edit(&mut self, ui: &mut egui::Ui) -> bool;
}

fn srgb(v: f32) -> u8 {
    (nimbus_io::image::srgb_encode(v) * 255.0 + 0.5) as u8
}

impl Editable for f32 {
    fn swatch(&self) -> Color32 {
        let g = srgb(*self);
        Color32::from_rgb(g, g, g)
    }
    fn edit(&mut self, ui: &mut egui::Ui) -> bool {
        ui.add(egui::DragValue::new(self).speed(0.01).range(0.0..=f32::MAX))
            .changed()
    }
}

impl Editable for Vec3 {
    fn swatch(&self) -> Color32 {
        Color32::from_rgb(srgb(self.x), srgb(self.y), srgb(self.z))
    }
    fn edit(&mut self, ui: &mut egui::Ui) -> bool {
        let mut rgb = self.to_array();
        let mut changed = ui.color_edit_button_rgb(&mut rgb).changed();
        // values past 1 (incandescence) are typed
        for c in &mut rgb {
            changed |= ui
                .add(egui::DragValue::new(c).speed(0.01).range(0.0..=f32::MAX))
                .changed();
        }
        *self = Vec3::from(rgb);
        changed
    }
}

/// The interpolations a point can have, with their names.
const INTERPS: [(RampInterp, &str); 4] = [
    (RampInterp::None, "none"),
    (RampInterp::Linear, "linear"),
    (RampInterp::Smooth, "smooth"),
    (RampInterp::Spline, "spline"),
];

/// Shows and edits `ramp`. `handles` gets each point's handle centre on screen (in points), in
/// order. True where the ramp changed.
pub fn ramp_editor<T: Editable>(
    ui: &mut egui::Ui,
    id: egui::Id,
    ramp: &mut Ramp<T>,
    handles: &mut Vec<Pos2>,
) -> bool {
    let mut entries: Vec<RampEntry<T>> = ramp.entries().to_vec();
    let mut selected: usize = ui.data(|d| d.get_temp(id)).unwrap_or(0);
    let mut changed = false;
    // a margin on the right keeps the last handle clear of the scroll bar
    let width = (ui.available_width() - 16.0).max(60.0);
    let (bar, bar_response) =
        ui.allocate_exact_size(Vec2::new(width, 18.0), Sense::click_and_drag());
    let painter = ui.painter();
    const STRIPS: usize = 64;
    for i in 0..STRIPS {
        let (a, b) = (i as f32 / STRIPS as f32, (i + 1) as f32 / STRIPS as f32);
        let strip = Rect::from_x_y_ranges(
            bar.lerp_inside([a, 0.0]).x..=bar.lerp_inside([b, 0.0]).x,
            bar.y_range(),
        );
        painter.rect_filled(strip, 0.0, ramp.eval(0.5 * (a + b)).swatch());
    }
    painter.rect_stroke(
        bar,
        0.0,
        Stroke::new(1.0, Color32::GRAY),
        egui::StrokeKind::Outside,
    );
    let at = |pos: Pos2| ((pos.x - bar.left()) / bar.width()).clamp(0.0, 1.0);
    if bar_response.double_clicked()
        && let Some(pos) = bar_response.interact_pointer_pos()
    {
        let x = at(pos);
        entries.push(RampEntry {
            position: x,
            value: ramp.eval(x),
            interp: RampInterp::Linear,
        });
        selected = entries.len() - 1;
        changed = true;
    }
    // the handles, under the bar
    let (row, _) = ui.allocate_exact_size(Vec2::new(width, 12.0), Sense::hover());
    handles.clear();
    for (i, e) in entries.iter_mut().enumerate() {
        let x = bar.left() + e.position.clamp(0.0, 1.0) * bar.width();
        let centre = Pos2::new(x, row.center().y);
        let hit = Rect::from_center_size(centre, Vec2::new(10.0, 12.0));
        let response = ui.interact(hit, id.with(i), Sense::click_and_drag());
        if response.clicked() || response.drag_started() {
            selected = i;
        }
        if response.dragged()
            && let Some(pos) = response.interact_pointer_pos()
        {
            e.position = at(pos);
            selected = i;
            changed = true;
        }
        let fill = if i == selected {
            Color32::WHITE
        } else {
            Color32::DARK_GRAY
        };
        let tip = Pos2::new(x, row.top());
        ui.painter().add(egui::Shape::convex_polygon(
            vec![
                tip,
                Pos2::new(x + 5.0, row.bottom()),
                Pos2::new(x - 5.0, row.bottom()),
            ],
            fill,
            Stroke::new(1.0, Color32::BLACK),
        ));
        handles.push(centre);
    }
    // keep the selection on the point it was on through the sort
    let mut order: Vec<usize> = (0..entries.len()).collect();
    order.sort_by(|&a, &b| entries[a].position.total_cmp(&entries[b].position));
    selected = order.iter().position(|&i| i == selected).unwrap_or(0);
    handles.sort_by(|a, b| a.x.total_cmp(&b.x));
    let mut entries: Vec<RampEntry<T>> = order.into_iter().map(|i| entries[i]).collect();
    let mut delete = false;
    let deletable = entries.len() > 1;
    if let Some(e) = entries.get_mut(selected) {
        ui.horizontal(|ui| {
            ui.label(format!("point {} at", selected + 1));
            changed |= ui
                .add(
                    egui::DragValue::new(&mut e.position)
                        .speed(0.005)
                        .range(0.0..=1.0),
                )
                .changed();
            changed |= e.value.edit(ui);
        });
        ui.horizontal(|ui| {
            ui.label("interpolation");
            let name = INTERPS
                .iter()
                .find(|(k, _)| *k == e.interp)
                .map_or("?", |(_, n)| n);
            egui::ComboBox::from_id_salt(id.with("interp"))
                .selected_text(name)
                .show_ui(ui, |ui| {
                    for (kind, name) in INTERPS {
                        changed |= ui.selectable_value(&mut e.interp, kind, name).changed();
                    }
                });
            delete = deletable && ui.button("Delete point").clicked();
        });
    }
    if delete {
        entries.remove(selected);
        selected = selected.saturating_sub(1);
        changed = true;
    }
    ui.data_mut(|d| d.insert_temp(id, selected));
    if changed {
        *ramp = Ramp::new(entries);
    }
    changed
}
