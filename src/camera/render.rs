//! Rendering: bright spots (the lamp, spurious reflexes) over a noisy background, in image
//! regions or whole frames. A lamp partly covered by the arm is the spot of its uncovered part
//! ([`Spot::covered_lamp`]).

use super::config::LampConfig;
use super::frame::{Frame, Rect};
use super::pinhole::PinholeCamera;
use nalgebra::{Point3, Vector2};
use rand::{Rng, RngExt};
use rand_distr::StandardNormal;

/// Contributions below this (gray levels) are not rendered: they cannot change a pixel's
/// rounded value by more than the sensor noise does.
const SPOT_CUTOFF: f64 = 0.25;
/// Largest half-width of a spot's region (pixels).
const MAX_SPOT_HALF_WIDTH: f64 = 64.0;

/// A Gaussian bright spot: `amplitude * exp(-|x - center|^2 / (2 s2))` gray levels, or, with a
/// covariance `cov`, `amplitude * exp(-(x - center)' cov^-1 (x - center) / 2)` (then `s2` is its
/// largest eigenvalue, which bounds the spot's extent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Spot {
    pub center: Vector2<f64>,
    pub amplitude: f64,
    pub s2: f64,
    /// `[xx, xy, yy]` (px^2) of an elongated spot: the uncovered part of a partly covered lamp.
    pub cov: Option<[f64; 3]>,
}

impl Spot {
    /// The lamp's spot for a camera: see [`LampConfig`] for the model. `lamp_cam` is the lamp
    /// centre in the camera frame, `uv` its projection.
    ///
    /// Through a distorting lens the disk is mapped by the lens: to first order by its local
    /// Jacobian `J` at the lamp ([`PinholeCamera::lens_jacobian`]), so the disk's second moment
    /// `rho^2/4 I` becomes `rho^2/4 J Jᵀ` (an ellipse, squeezed radially by a barrel lens towards
    /// the corners), and its energy `radiance * pi * rho^2` is kept (the same light, on another
    /// area): covariance `(blur_px^2 + 1/12) I + rho^2/4 J Jᵀ`, peak `radiance * rho^2 / (2
    /// sqrt(det))`. First order is the whole of it here: the lamp's disk is about one pixel in
    /// radius (2e-3 in normalised units at the suite's f = 525 px), and across it `J` changes
    /// by at most `|6 k1 r + 20 k2 r³|` = 0.5 (at `r` = 0.5, for the suite's lens `k1 = -0.25`,
    /// `k2 = 0.1`) times that, about 1e-3 of itself, while `J` itself differs from the identity
    /// by up to 27% (at the image corner, `r` = 0.80 undistorted: radially `1 + 3 k1 r² + 5 k2
    /// r⁴` = 0.73, across `1 + k1 r² + k2 r⁴` = 0.88). Without distortion the spot is computed
    /// exactly as before.
    pub fn lamp(
        cam: &PinholeCamera,
        lamp_cam: &Point3<f64>,
        uv: Vector2<f64>,
        cfg: &LampConfig,
        dimming: f64,
    ) -> Spot {
        let f = 0.5 * (cam.fx + cam.fy);
        let rho = f * cfg.radius / lamp_cam.z;
        if let Some(j) = cam.lens_jacobian(lamp_cam) {
            let k2 = cfg.blur_px * cfg.blur_px + 1.0 / 12.0;
            let jj = j * j.transpose();
            let a = 0.25 * rho * rho;
            let (xx, xy, yy) = (k2 + a * jj[(0, 0)], a * jj[(0, 1)], k2 + a * jj[(1, 1)]);
            let det = xx * yy - xy * xy;
            let s2 = 0.5 * (xx + yy) + (0.25 * (xx - yy) * (xx - yy) + xy * xy).sqrt();
            return Spot {
                center: uv,
                amplitude: cfg.radiance * dimming * rho * rho / (2.0 * det.sqrt()),
                s2,
                cov: Some([xx, xy, yy]),
            };
        }
        let s2 = cfg.blur_px * cfg.blur_px + 1.0 / 12.0 + 0.25 * rho * rho;
        Spot {
            center: uv,
            amplitude: cfg.radiance * dimming * rho * rho / (2.0 * s2),
            s2,
            cov: None,
        }
    }

    /// The lamp's spot when some samples of its disk are covered: `open` holds the image
    /// offsets (px, from `uv`) of the uncovered samples of the disk's `samples`. The spot has the
    /// energy of the uncovered part (the covered fraction's light is removed) and the first and
    /// second moments of its image, blurred as the whole lamp is ([`LampConfig`]: the same
    /// Gaussian approximation of disk, optical blur and pixel area, now of the part of the disk
    /// still seen): centre `uv + mean`, covariance `(blur_px^2 + 1/12) I + cov(open)`. `None`
    /// when the whole disk is covered.
    pub fn covered_lamp(
        cam: &PinholeCamera,
        lamp_cam: &Point3<f64>,
        uv: Vector2<f64>,
        cfg: &LampConfig,
        dimming: f64,
        open: &[Vector2<f64>],
        samples: usize,
    ) -> Option<Spot> {
        if open.is_empty() {
            return None;
        }
        let f = 0.5 * (cam.fx + cam.fy);
        let rho = f * cfg.radius / lamp_cam.z;
        let n = open.len() as f64;
        let mean = open.iter().sum::<Vector2<f64>>() / n;
        let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
        for o in open {
            let d = o - mean;
            xx += d.x * d.x;
            xy += d.x * d.y;
            yy += d.y * d.y;
        }
        let k2 = cfg.blur_px * cfg.blur_px + 1.0 / 12.0;
        let (xx, xy, yy) = (k2 + xx / n, xy / n, k2 + yy / n);
        let det = xx * yy - xy * xy;
        // The largest eigenvalue of the covariance.
        let s2 = 0.5 * (xx + yy) + (0.25 * (xx - yy) * (xx - yy) + xy * xy).sqrt();
        // Energy `radiance * pi * rho^2` times the uncovered fraction, over `2 pi sqrt(det)`.
        let fraction = n / samples as f64;
        Some(Spot {
            center: uv + mean,
            amplitude: fraction * cfg.radiance * dimming * rho * rho / (2.0 * det.sqrt()),
            s2,
            cov: Some([xx, xy, yy]),
        })
    }

    /// Half-width (pixels) beyond which the spot adds less than [`SPOT_CUTOFF`].
    fn half_width(&self) -> f64 {
        if self.amplitude <= SPOT_CUTOFF {
            return 0.0;
        }
        (2.0 * self.s2 * (self.amplitude / SPOT_CUTOFF).ln())
            .sqrt()
            .min(MAX_SPOT_HALF_WIDTH)
    }

    /// The pixels the spot covers, clipped to a `width x height` image; `None` if none.
    pub fn rect(&self, width: u32, height: u32) -> Option<Rect> {
        let h = self.half_width().max(0.5);
        let x_min = (self.center.x - h).ceil().max(0.0);
        let y_min = (self.center.y - h).ceil().max(0.0);
        let x_max = (self.center.x + h).floor().min(width as f64 - 1.0);
        let y_max = (self.center.y + h).floor().min(height as f64 - 1.0);
        (x_min <= x_max && y_min <= y_max && x_max >= 0.0 && y_max >= 0.0).then_some(Rect {
            x_min: x_min as u32,
            y_min: y_min as u32,
            x_max: x_max as u32,
            y_max: y_max as u32,
        })
    }

    /// Add the spot to a buffer covering `region` (row-major, region-sized).
    pub fn add_to(&self, buf: &mut [f32], region: &Rect, width: u32, height: u32) {
        let Some(r) = self.rect(width, height) else {
            return;
        };
        let x_min = r.x_min.max(region.x_min);
        let x_max = r.x_max.min(region.x_max);
        let y_min = r.y_min.max(region.y_min);
        let y_max = r.y_max.min(region.y_max);
        if x_min > x_max || y_min > y_max {
            return;
        }
        let stride = (region.x_max - region.x_min + 1) as usize;
        if let Some([xx, xy, yy]) = self.cov {
            // Not separable: the exponent per pixel, with the inverse covariance.
            let det = xx * yy - xy * xy;
            let (ixx, ixy, iyy) = (yy / det, -xy / det, xx / det);
            for y in y_min..=y_max {
                let dy = y as f64 - self.center.y;
                let row = (y - region.y_min) as usize * stride;
                for x in x_min..=x_max {
                    let dx = x as f64 - self.center.x;
                    let q = ixx * dx * dx + 2.0 * ixy * dx * dy + iyy * dy * dy;
                    buf[row + (x - region.x_min) as usize] +=
                        (self.amplitude * (-0.5 * q).exp()) as f32;
                }
            }
            return;
        }
        let inv = -0.5 / self.s2;
        // Separable: exp(-(dx^2 + dy^2) / 2 s2) = ex(dx) * ey(dy).
        let mut ex = [0f32; 2 * MAX_SPOT_HALF_WIDTH as usize + 2];
        let nx = (x_max - x_min + 1) as usize;
        for (i, e) in ex.iter_mut().take(nx).enumerate() {
            let dx = (x_min as usize + i) as f64 - self.center.x;
            *e = (inv * dx * dx).exp() as f32;
        }
        for y in y_min..=y_max {
            let dy = y as f64 - self.center.y;
            let ey = (self.amplitude * (inv * dy * dy).exp()) as f32;
            let row = (y - region.y_min) as usize * stride + (x_min - region.x_min) as usize;
            for (b, e) in buf[row..row + nx].iter_mut().zip(&ex[..nx]) {
                *b += ey * e;
            }
        }
    }
}

/// An 8-bit pixel value: round (half away from zero, as `f32::round`) and clip to 0..=255;
/// NaN gives 0. The same value as `v.round().clamp(0.0, 255.0) as u8` for every `f32` (unit
/// test below), without `roundf`, which the compiler does not inline on x86-64's baseline and
/// which was 4% of a kinematic run's instructions (two calls a rendered pixel).
#[inline]
pub(crate) fn to_u8(v: f32) -> u8 {
    // NaN, and every value that rounds to -0, to -1 or below (all clip to 0). Values in
    // (-0.5, 0) round to -0.0, which casts to 0 below as well.
    if v.is_nan() || v <= -0.5 {
        return 0;
    }
    if v >= 254.5 {
        return 255;
    }
    // Here -0.5 < v < 254.5: the cast truncates towards zero (to 0 for the negative values),
    // and `v - t` is exact (the fractional part of a float is a float), so `frac >= 0.5` is the
    // exact half-up test and the sum lies in 0..=254.
    let t = v as u8;
    let frac = v - f32::from(t);
    t + u8::from(frac >= 0.5)
}

/// Add sensor noise in place. With `sigma == 0` no random numbers are drawn.
pub(crate) fn add_noise(buf: &mut [f32], sigma: f32, rng: &mut impl Rng) {
    if sigma > 0.0 {
        for v in buf {
            let n: f32 = rng.sample(StandardNormal);
            *v += sigma * n;
        }
    }
}

/// Add sensor noise, round and clip to 8 bits.
pub(crate) fn quantize(mut buf: Vec<f32>, sigma: f32, rng: &mut impl Rng) -> Vec<u8> {
    add_noise(&mut buf, sigma, rng);
    buf.into_iter().map(to_u8).collect()
}

/// One region's gray levels before rounding: background, spots and noise.
pub(crate) fn render_region_float(
    region: &Rect,
    width: u32,
    height: u32,
    spots: &[Spot],
    background: f64,
    sigma: f64,
    rng: &mut impl Rng,
) -> Vec<f32> {
    let w = region.x_max - region.x_min + 1;
    let h = region.y_max - region.y_min + 1;
    let mut buf = vec![background as f32; (w * h) as usize];
    for s in spots {
        s.add_to(&mut buf, region, width, height);
    }
    add_noise(&mut buf, sigma as f32, rng);
    buf
}

/// A region's frame from its gray levels.
pub(crate) fn region_frame(region: &Rect, buf: &[f32]) -> Frame {
    Frame {
        x0: region.x_min,
        y0: region.y_min,
        width: region.x_max - region.x_min + 1,
        height: region.y_max - region.y_min + 1,
        data: buf.iter().map(|&v| to_u8(v)).collect(),
    }
}

/// Render a whole frame over a given base image (background plus arm shading, gray levels).
pub(crate) fn render_full_over(
    mut base: Vec<f32>,
    width: u32,
    height: u32,
    spots: &[Spot],
    sigma: f64,
    rng: &mut impl Rng,
) -> Frame {
    let region = Rect {
        x_min: 0,
        y_min: 0,
        x_max: width - 1,
        y_max: height - 1,
    };
    for s in spots {
        s.add_to(&mut base, &region, width, height);
    }
    Frame {
        x0: 0,
        y0: 0,
        width,
        height,
        data: quantize(base, sigma as f32, rng),
    }
}

#[cfg(test)]
mod tests {
    use super::to_u8;

    fn reference(v: f32) -> u8 {
        v.round().clamp(0.0, 255.0) as u8
    }

    /// Every float near each half-integer and integer of the range (where rounding turns),
    /// the extremes, and a million random bit patterns (NaNs, infinities, subnormals).
    #[test]
    fn to_u8_is_round_then_clip_for_every_kind_of_float() {
        let mut checked = 0usize;
        let mut check = |v: f32| {
            assert_eq!(
                to_u8(v),
                reference(v),
                "v = {v:e} (bits {:#x})",
                v.to_bits()
            );
            checked += 1;
        };
        for k in -4..=260 {
            for base in [k as f32, k as f32 + 0.5] {
                let (mut up, mut down) = (base, base);
                for _ in 0..64 {
                    check(up);
                    check(down);
                    up = up.next_up();
                    down = down.next_down();
                }
            }
        }
        for v in [
            0.0,
            -0.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            1e-45,
            -1e-45,
        ] {
            check(v);
        }
        // A fixed-seed xorshift over all bit patterns.
        let mut x: u32 = 0x9e37_79b9;
        for _ in 0..1_000_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            check(f32::from_bits(x));
            // and as often a value within the image's range
            check(f32::from_bits(x).rem_euclid(300.0) - 20.0);
        }
        assert!(checked > 2_000_000);
    }
}
