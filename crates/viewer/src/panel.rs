//! The side panel: every value it shows is edited live on the document's scene (the session takes
//! it without a shader compile where only values change), and the view's settings.

use crate::document::Document;
use crate::ramp_editor::{Editable, ramp_editor};
use crate::view::{Mode, StereoView};
use egui::{DragValue, Pos2, Slider, Ui};
use nimbus_scene::camera::StereoMode;
use nimbus_scene::fluid::FluidShading;
use nimbus_scene::grid::Interpolation;
use nimbus_scene::light::{Light, LightKind};
use nimbus_scene::ramp::Ramp;
use nimbus_scene::shading::{Dropoff, Input};
use nimbus_scene::texture::{Texture, TextureType};

/// What the panel asks of the viewer this frame.
#[derive(Debug, Default)]
pub struct Actions {
    /// A value of the scene changed.
    pub edited: bool,
    /// The camera moved (navigation on the image).
    pub moved: bool,
    /// The mode or the stereo rig changed: prepare anew.
    pub reset: bool,
    /// Show this frame of the sequence.
    pub frame: Option<i32>,
    /// Write the scene file.
    pub save_scene: bool,
    /// Write the image.
    pub save_image: bool,
    /// Frame everything.
    pub frame_all: bool,
}

/// The view settings the panel edits.
pub struct Settings {
    /// Ray march or splats.
    pub mode: Mode,
    /// Stereo: off, or shown as anaglyph or side by side.
    pub stereo: Option<StereoView>,
    /// The stereo rig's mode, interaxial and zero parallax.
    pub rig: nimbus_scene::camera::Stereo,
    /// The fluid scale once still.
    pub still_scale: f32,
    /// Playing the sequence.
    pub playing: bool,
    /// The last message (saved, or an error).
    pub status: String,
}

/// Each ramp point's handle on screen, by `container.ramp.point` (for scripted input).
pub type Handles = Vec<(String, Pos2)>;

/// Draws the panel's contents.
pub fn panel(
    ui: &mut Ui,
    doc: &mut Document,
    settings: &mut Settings,
    handles: &mut Handles,
) -> Actions {
    let mut act = Actions::default();
    handles.clear();
    ui.spacing_mut().slider_width = 150.0;
    ui.heading(
        doc.path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
    );
    ui.horizontal(|ui| {
        act.save_scene = ui.button("Save scene").on_hover_text("Ctrl+S").clicked();
        act.save_image = ui
            .button("Save image")
            .on_hover_text("Ctrl+Shift+S")
            .clicked();
        act.frame_all = ui.button("Frame all").on_hover_text("F").clicked();
    });
    if !settings.status.is_empty() {
        ui.label(&settings.status);
    }
    ui.separator();
    view_section(ui, settings, &mut act);
    if let Some(range) = doc.frames {
        ui.horizontal(|ui| {
            let mut frame = doc.frame;
            if ui
                .add(Slider::new(&mut frame, range.first..=range.last).text("frame"))
                .changed()
            {
                act.frame = Some(frame);
            }
            ui.checkbox(&mut settings.playing, "Play")
                .on_hover_text("Space");
        });
    }
    ui.separator();
    egui::ScrollArea::vertical()
        .auto_shrink(false)
        .show(ui, |ui| {
            for (i, c) in doc.scene.containers.iter_mut().enumerate() {
                egui::CollapsingHeader::new(format!("container {}: {}", i + 1, c.name))
                    .id_salt(("container", i))
                    .default_open(i == 0)
                    .show(ui, |ui| {
                        act.edited |= shading(ui, i, &mut c.shading, handles)
                    });
            }
            for (i, light) in doc.scene.lights.iter_mut().enumerate() {
                egui::CollapsingHeader::new(format!("light {}: {:?}", i + 1, light.kind))
                    .id_salt(("light", i))
                    .show(ui, |ui| act.edited |= light_editor(ui, light));
            }
        });
    act
}

fn view_section(ui: &mut Ui, s: &mut Settings, act: &mut Actions) {
    ui.horizontal(|ui| {
        let before = (s.mode, s.stereo);
        ui.selectable_value(&mut s.mode, Mode::March, "Ray march");
        ui.selectable_value(&mut s.mode, Mode::Splat, "Splats")
            .on_hover_text("P");
        egui::ComboBox::from_id_salt("stereo")
            .selected_text(match s.stereo {
                None => "mono",
                Some(StereoView::Anaglyph) => "anaglyph",
                Some(StereoView::SideBySide) => "side by side",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut s.stereo, None, "mono");
                ui.selectable_value(&mut s.stereo, Some(StereoView::Anaglyph), "anaglyph");
                ui.selectable_value(&mut s.stereo, Some(StereoView::SideBySide), "side by side");
            });
        act.reset |= before != (s.mode, s.stereo);
    });
    if s.stereo.is_some() {
        ui.horizontal(|ui| {
            let before = s.rig;
            for (mode, name) in [
                (StereoMode::OffAxis, "off-axis"),
                (StereoMode::Converged, "converged"),
                (StereoMode::Parallel, "parallel"),
            ] {
                ui.selectable_value(&mut s.rig.mode, mode, name);
            }
            act.reset |= before != s.rig;
        });
        ui.horizontal(|ui| {
            let before = s.rig;
            ui.label("interaxial");
            ui.add(
                DragValue::new(&mut s.rig.interaxial)
                    .speed(0.005)
                    .range(0.0..=f64::MAX),
            );
            ui.label("zero parallax");
            ui.add(
                DragValue::new(&mut s.rig.zero_parallax)
                    .speed(0.05)
                    .range(1e-3..=f64::MAX),
            );
            act.reset |= before != s.rig;
        });
    }
    act.edited |= ui
        .add(Slider::new(&mut s.still_scale, 0.05..=1.0).text("fluid scale"))
        .on_hover_text(
            "the volume pass's size once the view is still (moving frames pick their own)",
        )
        .changed();
}

fn combo<T: PartialEq + Copy + std::fmt::Debug>(
    ui: &mut Ui,
    id: impl std::hash::Hash + std::fmt::Debug,
    value: &mut T,
    all: &[T],
) -> bool {
    let mut changed = false;
    egui::ComboBox::from_id_salt(id)
        .selected_text(format!("{value:?}"))
        .show_ui(ui, |ui| {
            for v in all {
                changed |= ui.selectable_value(value, *v, format!("{v:?}")).changed();
            }
        });
    changed
}

fn all_of<T>(from: impl Fn(i64) -> Option<T>) -> Vec<T> {
    (0..64).map_while(from).collect()
}

/// One ramp with its input and bias.
fn ramp_section<T: Editable>(
    ui: &mut Ui,
    key: (usize, &str),
    ramp: &mut Ramp<T>,
    input: &mut Input,
    bias: &mut f32,
    handles: &mut Handles,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.strong(key.1);
        changed |= combo(
            ui,
            (key.0, key.1, "input"),
            input,
            &all_of(Input::from_maya),
        );
    });
    changed |= ui
        .add(Slider::new(bias, -1.0..=1.0).text("input bias"))
        .changed();
    let mut at = Vec::new();
    changed |= ramp_editor(
        ui,
        ui.make_persistent_id((key.0, key.1, "ramp")),
        ramp,
        &mut at,
    );
    handles.extend(
        at.into_iter()
            .enumerate()
            .map(|(p, pos)| (format!("{}.{}.{p}", key.0, key.1), pos)),
    );
    ui.add_space(4.0);
    changed
}

/// Rows of a label and its widget.
fn grid(ui: &mut Ui, id: impl std::hash::Hash + std::fmt::Debug, rows: impl FnOnce(&mut Ui)) {
    egui::Grid::new(id)
        .num_columns(2)
        .striped(false)
        .show(ui, rows);
}

fn shading(ui: &mut Ui, i: usize, s: &mut FluidShading, handles: &mut Handles) -> bool {
    let mut changed = false;
    changed |= ramp_section(
        ui,
        (i, "opacity"),
        &mut s.opacity,
        &mut s.opacity_input,
        &mut s.opacity_input_bias,
        handles,
    );
    changed |= ramp_section(
        ui,
        (i, "color"),
        &mut s.color,
        &mut s.color_input,
        &mut s.color_input_bias,
        handles,
    );
    changed |= ramp_section(
        ui,
        (i, "incandescence"),
        &mut s.incandescence,
        &mut s.incandescence_input,
        &mut s.incandescence_input_bias,
        handles,
    );
    grid(ui, (i, "shading"), |ui| {
        ui.label("transparency");
        changed |= ui.color_edit_button_rgb(&mut s.transparency).changed();
        ui.end_row();
        ui.label("density scale");
        changed |= ui
            .add(
                DragValue::new(&mut s.density_scale)
                    .speed(0.01)
                    .range(0.0..=f32::MAX),
            )
            .changed();
        ui.end_row();
        ui.label("dropoff");
        changed |= combo(
            ui,
            (i, "dropoff"),
            &mut s.dropoff_shape,
            &all_of(Dropoff::from_maya),
        );
        ui.end_row();
        ui.label("edge dropoff");
        changed |= ui
            .add(Slider::new(&mut s.edge_dropoff, 0.0..=1.0))
            .changed();
        ui.end_row();
        ui.label("quality");
        changed |= ui.add(Slider::new(&mut s.quality, 0.1..=10.0)).changed();
        ui.end_row();
        ui.label("interpolation");
        changed |= combo(
            ui,
            (i, "interp"),
            &mut s.render_interpolator,
            &[Interpolation::Linear, Interpolation::Smooth],
        );
        ui.end_row();
        ui.label("self shadowing");
        changed |= ui.checkbox(&mut s.self_shadowing, "").changed();
        ui.end_row();
        ui.label("shadow opacity");
        changed |= ui
            .add(Slider::new(&mut s.shadow_opacity, 0.0..=1.0))
            .changed();
        ui.end_row();
        ui.label("real lights");
        changed |= ui.checkbox(&mut s.real_lights, "").changed();
        ui.end_row();
        ui.label("ambient");
        ui.horizontal(|ui| {
            changed |= ui
                .add(Slider::new(&mut s.ambient_brightness, 0.0..=2.0))
                .changed();
            changed |= ui.color_edit_button_rgb(&mut s.ambient_color).changed();
        });
        ui.end_row();
    });
    egui::CollapsingHeader::new("texture")
        .id_salt((i, "texture"))
        .show(ui, |ui| changed |= texture(ui, i, &mut s.texture));
    changed
}

fn texture(ui: &mut Ui, i: usize, t: &mut Texture) -> bool {
    let mut changed = false;
    grid(ui, (i, "texture grid"), |ui| {
        ui.label("type");
        changed |= combo(
            ui,
            (i, "texture type"),
            &mut t.texture_type,
            &all_of(TextureType::from_maya),
        );
        ui.end_row();
        for (on, gain, name) in [
            (&mut t.color_texture, &mut t.color_tex_gain, "color"),
            (
                &mut t.incand_texture,
                &mut t.incand_tex_gain,
                "incandescence",
            ),
            (&mut t.opacity_texture, &mut t.opacity_tex_gain, "opacity"),
        ] {
            changed |= ui.checkbox(on, name).changed();
            changed |= ui.add(Slider::new(gain, 0.0..=1.0).text("gain")).changed();
            ui.end_row();
        }
        ui.label("invert, inflection");
        ui.horizontal(|ui| {
            changed |= ui.checkbox(&mut t.invert_texture, "").changed();
            changed |= ui.checkbox(&mut t.inflection, "").changed();
        });
        ui.end_row();
        let mut value =
            |ui: &mut Ui, v: &mut f32, range: std::ops::RangeInclusive<f32>, name: &str| {
                ui.label(name);
                changed |= ui.add(Slider::new(v, range)).changed();
                ui.end_row();
            };
        value(ui, &mut t.amplitude, 0.0..=2.0, "amplitude");
        value(ui, &mut t.ratio, 0.0..=1.0, "ratio");
        value(ui, &mut t.threshold, -1.0..=1.0, "threshold");
        value(ui, &mut t.frequency, 0.0..=20.0, "frequency");
        value(ui, &mut t.frequency_ratio, 1.0..=10.0, "frequency ratio");
        value(ui, &mut t.implode, -2.0..=2.0, "implode");
        if t.texture_type == TextureType::Billow {
            value(ui, &mut t.billow_density, 0.0..=1.0, "billow density");
            value(ui, &mut t.spottyness, 0.0..=1.0, "spottyness");
            value(ui, &mut t.size_rand, 0.0..=1.0, "size rand");
            value(ui, &mut t.randomness, 0.0..=1.0, "randomness");
        }
        ui.label("octaves");
        changed |= ui.add(Slider::new(&mut t.depth_max, 1..=20)).changed();
        ui.end_row();
        if t.texture_type == TextureType::VolumeWave {
            ui.label("waves");
            changed |= ui.add(Slider::new(&mut t.num_waves, 1..=32)).changed();
            ui.end_row();
        }
    });
    changed
}

fn light_editor(ui: &mut Ui, l: &mut Light) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let mut rgb = l.color.to_array();
        changed |= ui.color_edit_button_rgb(&mut rgb).changed();
        l.color = glam::Vec3::from(rgb);
        ui.label("intensity");
        changed |= ui
            .add(DragValue::new(&mut l.intensity).speed(0.01))
            .changed();
        changed |= ui.checkbox(&mut l.shadows, "shadows").changed();
    });
    if matches!(l.kind, LightKind::Point | LightKind::Spot) {
        ui.horizontal(|ui| {
            ui.label("position");
            for c in 0..3 {
                changed |= ui
                    .add(DragValue::new(&mut l.position[c]).speed(0.02))
                    .changed();
            }
        });
    }
    if l.kind == LightKind::Spot {
        let mut cone = l.cone_angle.to_degrees();
        let mut penumbra = l.penumbra_angle.to_degrees();
        if ui
            .add(Slider::new(&mut cone, 0.5..=179.5).text("cone°"))
            .changed()
            | ui.add(Slider::new(&mut penumbra, -20.0..=20.0).text("penumbra°"))
                .changed()
            | ui.add(Slider::new(&mut l.dropoff, 0.0..=50.0).text("dropoff"))
                .changed()
        {
            l.cone_angle = cone.to_radians();
            l.penumbra_angle = penumbra.to_radians();
            changed = true;
        }
    }
    changed
}
