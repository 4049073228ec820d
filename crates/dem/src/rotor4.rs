//! The clumps' free-rotor drift and ω from L, four clumps at a time.
//!
//! [`crate::clump::free_rotation`] is a chain of five dependent sub-rotations
//! per clump, so one clump at a time leaves the core waiting on latencies for
//! most of the clump stage. Here four clumps go
//! through the chain side by side, one per vector lane: every lane performs
//! exactly the scalar code's operations in its order (glam's quaternion–vector
//! product and normalisation written out, selects for the skipped zero-angle
//! sub-steps), so the results are the same bits; a test checks this. A lane
//! whose half angle leaves the series' range takes the library's `sin_cos`, as
//! the scalar code does.

use glam::{DQuat, DVec3};

/// Lanes per group.
pub(crate) const LANES: usize = 4;

type L = [f64; LANES];

/// glam's `DQuat::mul_vec3` for (w, x, y, z) and v, lane by lane.
#[inline(always)]
fn rotate(q: [L; 4], v: [L; 3]) -> [L; 3] {
    let [w, x, y, z] = q;
    let mut out = [[0.0; LANES]; 3];
    for l in 0..LANES {
        let (bx, by, bz) = (x[l], y[l], z[l]);
        let (vx, vy, vz) = (v[0][l], v[1][l], v[2][l]);
        let b2 = bx * bx + by * by + bz * bz;
        let a = w[l] * w[l] - b2;
        let d = (vx * bx + vy * by + vz * bz) * 2.0;
        let (cx, cy, cz) = (by * vz - vy * bz, bz * vx - vz * bx, bx * vy - vx * by);
        let w2 = w[l] * 2.0;
        out[0][l] = vx * a + bx * d + cx * w2;
        out[1][l] = vy * a + by * d + cy * w2;
        out[2][l] = vz * a + bz * d + cz * w2;
    }
    out
}

/// The conjugate (the inverse of a unit quaternion).
#[inline(always)]
fn conjugate(q: [L; 4]) -> [L; 4] {
    let [w, x, y, z] = q;
    [w, x.map(|a| -a), y.map(|a| -a), z.map(|a| -a)]
}

fn unpack(q: &[DQuat; LANES]) -> [L; 4] {
    [
        q.map(|q| q.w),
        q.map(|q| q.x),
        q.map(|q| q.y),
        q.map(|q| q.z),
    ]
}

fn unpack3(v: &[DVec3; LANES]) -> [L; 3] {
    [v.map(|v| v.x), v.map(|v| v.y), v.map(|v| v.z)]
}

fn pack3(v: [L; 3]) -> [DVec3; LANES] {
    std::array::from_fn(|l| DVec3::new(v[0][l], v[1][l], v[2][l]))
}

/// `free_rotation` of four clumps: orientations `q` after a torque-free drift
/// of `dt` with world angular momenta `l_world` and principal moments `inertia`.
#[inline(always)]
fn free_rotation_lanes(
    q: &[DQuat; LANES],
    l_world: &[DVec3; LANES],
    inertia: &[DVec3; LANES],
    dt: f64,
) -> [DQuat; LANES] {
    let q4 = unpack(q);
    let lb = rotate(conjugate(q4), unpack3(l_world));
    let [mut w, mut x, mut y, mut z] = q4;
    let mut lv = lb;
    let inv = unpack3(&inertia.map(|i| i.recip()));
    let half = 0.5 * dt;
    for (k, h) in [(0, half), (1, half), (2, dt), (1, half), (0, half)] {
        let mut theta = [0.0; LANES];
        for l in 0..LANES {
            theta[l] = lv[k][l] * inv[k][l] * h;
        }
        let (s, c) = half_angle_sin_cos_lanes(theta);
        for l in 0..LANES {
            let (s, c) = (s[l], c[l]);
            let (ct, st) = (c * c - s * s, 2.0 * s * c);
            // a zero angle is skipped in the scalar code: keep the lane as it is
            let skip = theta[l] == 0.0;
            let (w0, x0, y0, z0) = (w[l], x[l], y[l], z[l]);
            let (nw, nx, ny, nz, a, b, na, nb);
            match k {
                0 => {
                    (nw, nx, ny, nz) = (
                        w0 * c - x0 * s,
                        x0 * c + w0 * s,
                        y0 * c + z0 * s,
                        z0 * c - y0 * s,
                    );
                    (a, b) = (1, 2);
                    (na, nb) = (lv[1][l] * ct + lv[2][l] * st, lv[2][l] * ct - lv[1][l] * st);
                }
                1 => {
                    (nw, nx, ny, nz) = (
                        w0 * c - y0 * s,
                        x0 * c - z0 * s,
                        y0 * c + w0 * s,
                        z0 * c + x0 * s,
                    );
                    (a, b) = (0, 2);
                    (na, nb) = (lv[0][l] * ct - lv[2][l] * st, lv[2][l] * ct + lv[0][l] * st);
                }
                _ => {
                    (nw, nx, ny, nz) = (
                        w0 * c - z0 * s,
                        x0 * c + y0 * s,
                        y0 * c - x0 * s,
                        z0 * c + w0 * s,
                    );
                    (a, b) = (0, 1);
                    (na, nb) = (lv[0][l] * ct + lv[1][l] * st, lv[1][l] * ct - lv[0][l] * st);
                }
            }
            if !skip {
                (w[l], x[l], y[l], z[l]) = (nw, nx, ny, nz);
                (lv[a][l], lv[b][l]) = (na, nb);
            }
        }
    }
    // DQuat::normalize: (x, y, z, w) · 1/√(x² + y² + z² + w²)
    std::array::from_fn(|l| {
        let len = (x[l] * x[l] + y[l] * y[l] + z[l] * z[l] + w[l] * w[l]).sqrt();
        let r = 1.0 / len;
        DQuat::from_xyzw(x[l] * r, y[l] * r, z[l] * r, w[l] * r)
    })
}

/// `half_angle_sin_cos` lane by lane: the series where it is exact, else `sin_cos`.
#[inline(always)]
fn half_angle_sin_cos_lanes(theta: L) -> (L, L) {
    let (mut s, mut c) = ([0.0; LANES], [0.0; LANES]);
    let mut series = true;
    for l in 0..LANES {
        let (sl, cl) = crate::clump::half_angle_series(theta[l]);
        s[l] = sl;
        c[l] = cl;
        series &= (0.5 * theta[l]).abs() < crate::clump::HALF_ANGLE_SERIES_LIMIT;
    }
    if !series {
        for l in 0..LANES {
            (s[l], c[l]) = crate::clump::half_angle_sin_cos(theta[l]);
        }
    }
    (s, c)
}

/// `angular_velocity` of four clumps: q · ((q⁻¹ · L) / I).
#[inline(always)]
fn angular_velocity_lanes(
    q: &[DQuat; LANES],
    l_world: &[DVec3; LANES],
    inertia: &[DVec3; LANES],
) -> [DVec3; LANES] {
    let q4 = unpack(q);
    let mut body = rotate(conjugate(q4), unpack3(l_world));
    let i = unpack3(inertia);
    for a in 0..3 {
        for l in 0..LANES {
            body[a][l] /= i[a][l];
        }
    }
    pack3(rotate(q4, body))
}

/// The drift of four clumps: new orientations and angular velocities.
pub(crate) fn rotate_lanes(
    q: &[DQuat; LANES],
    l_world: &[DVec3; LANES],
    inertia: &[DVec3; LANES],
    dt: f64,
) -> ([DQuat; LANES], [DVec3; LANES]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above)
        return unsafe { rotate_lanes_avx2(q, l_world, inertia, dt) };
    }
    rotate_lanes_generic(q, l_world, inertia, dt)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rotate_lanes_avx2(
    q: &[DQuat; LANES],
    l_world: &[DVec3; LANES],
    inertia: &[DVec3; LANES],
    dt: f64,
) -> ([DQuat; LANES], [DVec3; LANES]) {
    rotate_lanes_generic(q, l_world, inertia, dt)
}

#[inline(always)]
fn rotate_lanes_generic(
    q: &[DQuat; LANES],
    l_world: &[DVec3; LANES],
    inertia: &[DVec3; LANES],
    dt: f64,
) -> ([DQuat; LANES], [DVec3; LANES]) {
    let q_new = free_rotation_lanes(q, l_world, inertia, dt);
    let w = angular_velocity_lanes(&q_new, l_world, inertia);
    (q_new, w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clump::{angular_velocity, free_rotation};
    use rand::{RngExt, SeedableRng};

    #[test]
    fn four_lanes_give_the_bits_of_the_scalar_rotor() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut v = |s: f64| {
            DVec3::new(
                rng.random_range(-s..s),
                rng.random_range(-s..s),
                rng.random_range(-s..s),
            )
        };
        for round in 0..2000 {
            let q: [DQuat; LANES] = std::array::from_fn(|_| {
                let a = v(1.0);
                DQuat::from_xyzw(a.x, a.y, a.z, 0.7).normalize()
            });
            // spins from tiny to fast (the library sin_cos branch), and exact zeros
            let scale = [1e-6, 1e-3, 1.0, 1e3][round % 4];
            let mut l: [DVec3; LANES] = std::array::from_fn(|_| v(scale));
            if round % 7 == 0 {
                l[1] = DVec3::ZERO;
                l[2].y = 0.0;
            }
            let inertia: [DVec3; LANES] =
                std::array::from_fn(|_| v(1.0).abs() + DVec3::splat(1e-3));
            let dt = 1e-4;
            let (q4, w4) = rotate_lanes(&q, &l, &inertia, dt);
            for k in 0..LANES {
                let qs = free_rotation(q[k], l[k], inertia[k], dt);
                let ws = angular_velocity(qs, l[k], inertia[k]);
                let bits = |q: DQuat| q.to_array().map(f64::to_bits);
                assert_eq!(bits(q4[k]), bits(qs), "round {round} lane {k}");
                assert_eq!(
                    w4[k].to_array().map(f64::to_bits),
                    ws.to_array().map(f64::to_bits),
                    "round {round} lane {k}"
                );
            }
        }
    }
}
