//! Small rigid-body helpers: 3-vectors, row-major 3×3 rotation matrices and unit quaternions
//! (w, x, y, z), in MuJoCo's conventions.
//!
//! MuJoCo stores body orientations as row-major matrices (`xmat`) and quaternions; the scene
//! placement and the metric computations need only these few operations, so they are written here
//! rather than pulling in a linear-algebra crate.

pub type Vec3 = [f64; 3];
/// Row-major 3×3 matrix, as MuJoCo's `xmat`.
pub type Mat3 = [f64; 9];
/// Unit quaternion (w, x, y, z).
pub type Quat = [f64; 4];

pub const IDENTITY: Mat3 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// `m · v`.
pub fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}

/// `mᵀ · v`: expresses a world vector in the frame whose axes are the columns of `m`.
pub fn mat_t_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
        m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
        m[2] * v[0] + m[5] * v[1] + m[8] * v[2],
    ]
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            out[3 * r + c] = (0..3).map(|k| a[3 * r + k] * b[3 * k + c]).sum();
        }
    }
    out
}

/// The matrix whose columns are the given axes.
pub fn from_columns(x: Vec3, y: Vec3, z: Vec3) -> Mat3 {
    [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]]
}

/// Rotation by `angle` (rad) about the unit axis `axis`.
pub fn axis_angle(axis: Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let [x, y, z] = axis;
    [
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    ]
}

/// The unit quaternion of a rotation matrix (w ≥ 0), by Shepperd's method.
pub fn mat_to_quat(m: &Mat3) -> Quat {
    let trace = m[0] + m[4] + m[8];
    let q = if trace > 0.0 {
        let s = (trace + 1.0).sqrt() * 2.0;
        [
            0.25 * s,
            (m[7] - m[5]) / s,
            (m[2] - m[6]) / s,
            (m[3] - m[1]) / s,
        ]
    } else if m[0] > m[4] && m[0] > m[8] {
        let s = (1.0 + m[0] - m[4] - m[8]).sqrt() * 2.0;
        [
            (m[7] - m[5]) / s,
            0.25 * s,
            (m[1] + m[3]) / s,
            (m[2] + m[6]) / s,
        ]
    } else if m[4] > m[8] {
        let s = (1.0 + m[4] - m[0] - m[8]).sqrt() * 2.0;
        [
            (m[2] - m[6]) / s,
            (m[1] + m[3]) / s,
            0.25 * s,
            (m[5] + m[7]) / s,
        ]
    } else {
        let s = (1.0 + m[8] - m[0] - m[4]).sqrt() * 2.0;
        [
            (m[3] - m[1]) / s,
            (m[2] + m[6]) / s,
            (m[5] + m[7]) / s,
            0.25 * s,
        ]
    };
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let sign = if q[0] < 0.0 { -1.0 } else { 1.0 };
    [
        sign * q[0] / n,
        sign * q[1] / n,
        sign * q[2] / n,
        sign * q[3] / n,
    ]
}

/// The rotation matrix of a quaternion (w x y z); the quaternion is normalised first.
pub fn quat_to_mat(q: Quat) -> Mat3 {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let [w, x, y, z] = [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
    [
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - z * w),
        2.0 * (x * z + y * w),
        2.0 * (x * y + z * w),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - x * w),
        2.0 * (x * z - y * w),
        2.0 * (y * z + x * w),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

/// The transpose of a rotation: its inverse.
pub fn transpose(m: &Mat3) -> Mat3 {
    [m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]]
}

/// Vector `row` of a flat run of 3-vectors (`x0, y0, z0, x1, …`, as a fixed-size list column
/// stores them).
pub fn vec3_at(values: &[f64], row: usize) -> Vec3 {
    [values[3 * row], values[3 * row + 1], values[3 * row + 2]]
}

/// Matrix `row` of a flat run of row-major 3×3 matrices.
pub fn mat3_at(values: &[f64], row: usize) -> Mat3 {
    let mut m = [0.0; 9];
    m.copy_from_slice(&values[9 * row..9 * row + 9]);
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_round_trips_through_its_matrix() {
        let m = mat_mul(
            &axis_angle([1.0, 0.0, 0.0], 0.7),
            &axis_angle([0.0, 0.0, 1.0], -1.9),
        );
        let back = quat_to_mat(mat_to_quat(&m));
        for i in 0..9 {
            assert!((back[i] - m[i]).abs() < 1e-12, "{back:?} vs {m:?}");
        }
    }

    #[test]
    fn quaternion_of_axis_angle_matches_the_half_angle_formula() {
        let m = axis_angle([0.0, 0.0, 1.0], 0.5);
        let q = mat_to_quat(&m);
        let expected = [(0.25f64).cos(), 0.0, 0.0, (0.25f64).sin()];
        for i in 0..4 {
            assert!((q[i] - expected[i]).abs() < 1e-12, "{q:?} vs {expected:?}");
        }
    }

    #[test]
    fn transpose_product_inverts_a_rotation() {
        let m = mat_mul(
            &axis_angle([1.0, 0.0, 0.0], 0.3),
            &axis_angle([0.0, 1.0, 0.0], -1.1),
        );
        let v = [0.1, -0.2, 0.3];
        let back = mat_t_vec(&m, mat_vec(&m, v));
        for i in 0..3 {
            assert!((back[i] - v[i]).abs() < 1e-12);
        }
    }
}
