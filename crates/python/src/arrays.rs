//! numpy arrays in and out: grids indexed [x, y, z] (any order, strides, float32 or float16),
//! images (H, W, 4) float32, matrices, and PNG bytes for Jupyter.

use super::*;

/// A scalar grid from a 3-D float32 or float16 array indexed [x, y, z] (any order or strides).
pub(crate) fn scalar_grid(name: &str, array: &Bound<'_, PyAny>) -> PyResult<ScalarGrid> {
    let values: Vec<f32>;
    let shape: [usize; 3];
    if let Ok(a) = array.extract::<PyReadonlyArray3<'_, f32>>() {
        let v = a.as_array();
        shape = [v.shape()[0], v.shape()[1], v.shape()[2]];
        values = x_fastest(&v);
    } else if let Ok(a) = array.extract::<PyReadonlyArray3<'_, half::f16>>() {
        let v = a.as_array().mapv(f32::from);
        shape = [v.shape()[0], v.shape()[1], v.shape()[2]];
        values = x_fastest(&v.view());
    } else {
        return Err(wrong_array(
            name,
            array,
            "a 3-D float32 or float16 array (x, y, z)",
        ));
    }
    if let Some(bad) = values.iter().position(|v| !v.is_finite()) {
        return Err(SceneError::new_err(format!(
            "{name}: voxel {bad} is not finite"
        )));
    }
    let res = glam::UVec3::new(shape[0] as u32, shape[1] as u32, shape[2] as u32);
    ScalarGrid::new(res, values).map_err(|e| SceneError::new_err(format!("{name}: {e}")))
}

/// A velocity grid from a 4-D float32 or float16 array indexed [x, y, z, component].
pub(crate) fn vector_grid(name: &str, array: &Bound<'_, PyAny>) -> PyResult<VectorGrid> {
    let view: Array4<f32> = if let Ok(a) = array.extract::<numpy::PyReadonlyArray4<'_, f32>>() {
        a.as_array().to_owned()
    } else if let Ok(a) = array.extract::<numpy::PyReadonlyArray4<'_, half::f16>>() {
        a.as_array().mapv(f32::from)
    } else {
        return Err(wrong_array(
            name,
            array,
            "a 4-D float32 or float16 array (x, y, z, 3)",
        ));
    };
    let s = view.shape();
    if s[3] != 3 {
        return Err(SceneError::new_err(format!(
            "{name}: its last axis holds {} components, not 3",
            s[3]
        )));
    }
    let v: ArrayView4<'_, f32> = view.view();
    let mut values = Vec::with_capacity(s[0] * s[1] * s[2]);
    for k in 0..s[2] {
        for j in 0..s[1] {
            for i in 0..s[0] {
                let c = [v[[i, j, k, 0]], v[[i, j, k, 1]], v[[i, j, k, 2]]];
                if !c.iter().all(|x| x.is_finite()) {
                    return Err(SceneError::new_err(format!(
                        "{name}: voxel ({i}, {j}, {k}) is not finite"
                    )));
                }
                values.push(c);
            }
        }
    }
    let res = glam::UVec3::new(s[0] as u32, s[1] as u32, s[2] as u32);
    VectorGrid::new(res, values).map_err(|e| SceneError::new_err(format!("{name}: {e}")))
}

pub(crate) fn x_fastest(v: &ArrayView3<'_, f32>) -> Vec<f32> {
    let s = v.shape();
    let mut out = Vec::with_capacity(v.len());
    for k in 0..s[2] {
        for j in 0..s[1] {
            for i in 0..s[0] {
                out.push(v[[i, j, k]]);
            }
        }
    }
    out
}

pub(crate) fn wrong_array(name: &str, array: &Bound<'_, PyAny>, wanted: &str) -> PyErr {
    let described = match array.cast::<numpy::PyUntypedArray>() {
        Ok(a) => format!(
            "a {}-D {} array of shape {:?}",
            a.ndim(),
            a.dtype(),
            a.shape()
        ),
        Err(_) => format!(
            "a {}",
            array
                .get_type()
                .name()
                .map_or("?".into(), |n| n.to_string())
        ),
    };
    PyTypeError::new_err(format!("{name} must be {wanted}; got {described}"))
}

/// A grid (x fastest) as a numpy array indexed [x, y, z].
pub(crate) fn grid_array<'py>(py: Python<'py>, g: &ScalarGrid) -> PyResult<Bound<'py, PyAny>> {
    let r = g.resolution();
    let a = Array3::from_shape_vec(
        (r.z as usize, r.y as usize, r.x as usize),
        g.data().to_vec(),
    )
    .map_err(|e| SceneError::new_err(e.to_string()))?;
    Ok(a.reversed_axes().into_pyarray(py).into_any())
}

pub(crate) fn vector_array<'py>(py: Python<'py>, g: &VectorGrid) -> PyResult<Bound<'py, PyAny>> {
    let r = g.resolution();
    let data: Vec<f32> = g.data().iter().flatten().copied().collect();
    let a = Array4::from_shape_vec((r.z as usize, r.y as usize, r.x as usize, 3), data)
        .map_err(|e| SceneError::new_err(e.to_string()))?;
    // [z, y, x, c] → [x, y, z, c]
    Ok(a.permuted_axes([2, 1, 0, 3]).into_pyarray(py).into_any())
}

pub(crate) fn matrix<'py>(py: Python<'py>, m: glam::DMat4) -> Bound<'py, PyAny> {
    // rows of the matrix (numpy's [row, column])
    let cols = m.to_cols_array_2d();
    let a = Array2::from_shape_fn((4, 4), |(r, c)| cols[c][r]);
    a.into_pyarray(py).into_any()
}

pub(crate) fn grids_dict<'py>(py: Python<'py>, grids: &Grids) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, grid) in [
        ("density", &grids.density),
        ("temperature", &grids.temperature),
        ("fuel", &grids.fuel),
        ("pressure", &grids.pressure),
        ("falloff", &grids.falloff),
    ] {
        if let Some(g) = grid {
            d.set_item(name, grid_array(py, g)?)?;
        }
    }
    if let Some(v) = &grids.velocity {
        d.set_item("velocity", vector_array(py, v)?)?;
    }
    Ok(d)
}

pub(crate) fn image_array<'py>(py: Python<'py>, image: &Image) -> Bound<'py, PyArray3<f32>> {
    let data: Vec<f32> = image.pixels.iter().flatten().copied().collect();
    let a = Array3::from_shape_vec((image.height as usize, image.width as usize, 4), data)
        .unwrap_or_else(|_| Array3::zeros((image.height as usize, image.width as usize, 4)));
    a.into_pyarray(py)
}

/// An (H, W, 4) float32 array (or anything numpy makes one of) as an image.
pub(crate) fn array_image(array: &Bound<'_, PyAny>) -> PyResult<Image> {
    let Ok(a) = array.extract::<PyReadonlyArray3<'_, f32>>() else {
        return Err(wrong_array("image", array, "an (H, W, 4) float32 array"));
    };
    let v = a.as_array();
    let s = v.shape();
    if s[2] != 4 {
        return Err(wrong_array("image", array, "an (H, W, 4) float32 array"));
    }
    let pixels = (0..s[0])
        .flat_map(|y| (0..s[1]).map(move |x| (y, x)))
        .map(|(y, x)| [v[[y, x, 0]], v[[y, x, 1]], v[[y, x, 2]], v[[y, x, 3]]])
        .collect();
    Ok(Image {
        width: s[1] as u32,
        height: s[0] as u32,
        pixels,
    })
}

pub(crate) fn png_bytes<'py>(
    py: Python<'py>,
    image: &Image,
    background: [f32; 3],
) -> PyResult<Bound<'py, PyBytes>> {
    let dir = std::env::temp_dir().join(format!("nimbus-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(file_error)?;
    let path = dir.join(format!("{:p}.png", image));
    nimbus_io::image::write(&path, image, background, None).map_err(file_error)?;
    let bytes = std::fs::read(&path).map_err(file_error)?;
    let _ = std::fs::remove_file(&path);
    Ok(PyBytes::new(py, &bytes))
}
