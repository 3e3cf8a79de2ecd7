//! An object's transform (`translate`, `rotate`, `scale` or `matrix` in `[[object]]`), and
//! the rotation value that `[environment]` shares.

use glam::{Mat3, Mat4, Vec3};

use super::reader::{Result, Table, Value};
use crate::error::ErrorKind;
use crate::object::trs;

/// A rotation: `[x, y, z]` Euler degrees (x first, then y, then z, fixed axes) or
/// `{ axis = [x, y, z], degrees = a }`.
pub(super) fn read_rotation(v: &Value) -> Result<Mat3> {
    if v.is_table() {
        let t = v.table()?;
        let axis = t.want("axis", Some("the rotation axis [x, y, z]"));
        let degrees = t.want("degrees", Some("the angle in degrees"));
        t.finish()?;
        let axis = axis.get()?.direction()?;
        let degrees = degrees.get()?.f32()?;
        return Ok(crate::object::axis_angle_degrees(axis, degrees));
    }
    if !v.is_array() {
        return Err(v.wrong("[x, y, z] angles in degrees, or { axis = [x, y, z], degrees = a }"));
    }
    Ok(crate::object::euler_xyz_degrees(v.vec3()?))
}

/// `translate` / `rotate` / `scale` (T · R · S), or `matrix`, of the object table `t`.
pub(super) fn read(t: &Table) -> Result<Mat4> {
    let translate = t.get("translate");
    let rotate = t.get("rotate");
    let scale = t.get("scale");
    if let Some(m) = t.get("matrix") {
        if let Some(k) = [&translate, &rotate, &scale].into_iter().flatten().next() {
            return Err(t.doc.error(
                &t.key_span(&k.key).unwrap_or(k.span()),
                ErrorKind::Conflict {
                    context: t.ctx.clone(),
                    message: format!(
                        "`{}` and `matrix` both place the object; use one or the other",
                        k.key
                    ),
                },
            ));
        }
        return read_matrix(&m);
    }
    let translate = translate.map_or(Ok(Vec3::ZERO), |v| v.vec3())?;
    let rotation = rotate.map_or(Ok(Mat3::IDENTITY), |v| read_rotation(&v))?;
    let scale = scale.map_or(Ok(Vec3::ONE), |v| {
        let s = if v.is_array() {
            v.vec3()?
        } else {
            Vec3::splat(v.f32()?)
        };
        if s.min_element().abs() == 0.0 || s.x == 0.0 || s.y == 0.0 || s.z == 0.0 {
            return Err(v.out_of_range(
                format!("[{}, {}, {}]", s.x, s.y, s.z),
                "a scale of 0 flattens the object; every factor must be nonzero",
            ));
        }
        Ok(s)
    })?;
    Ok(trs(translate, rotation, scale))
}

/// `matrix = [[a, b, c, tx], ...]`: affine and invertible.
fn read_matrix(m: &Value) -> Result<Mat4> {
    let expected = "4 rows of 4 numbers [[...], [...], [...], [...]] (row-major, as written)";
    let rows = m.array(expected)?;
    let [.., last] = &rows[..] else {
        return Err(m.wrong(expected));
    };
    if rows.len() != 4 {
        return Err(m.wrong(expected));
    }
    let mut r = [[0.0f32; 4]; 4];
    for (out, row) in r.iter_mut().zip(&rows) {
        *out = row.numbers::<4>(expected)?;
    }
    if r[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(
            last.invalid("the last row must be [0, 0, 0, 1]: an object transform is affine")
        );
    }
    // Written row by row, as matrices are printed (docs/conventions.md); glam stores columns.
    let matrix = Mat4::from_cols_array_2d(&r).transpose();
    if matrix.determinant().abs() < 1e-12 {
        return Err(m.invalid("the matrix is singular (determinant 0): it flattens the object"));
    }
    Ok(matrix)
}
