//! Image regions and PNG export.

use std::path::Path;

/// A rectangular region of an 8-bit monochrome camera image (a whole frame when
/// `x0 = y0 = 0` and the size is the camera's). Pixel `(x, y)` of the camera image is
/// `data[(y - y0) * width + (x - x0)]`; pixel centres are at integer image coordinates.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// Column of the region's left edge in the camera image.
    pub x0: u32,
    /// Row of the region's top edge in the camera image.
    pub y0: u32,
    pub width: u32,
    pub height: u32,
    /// Row-major gray levels, `width * height` of them.
    pub data: Vec<u8>,
}

impl Frame {
    /// A region filled with one gray level.
    pub fn filled(x0: u32, y0: u32, width: u32, height: u32, level: u8) -> Self {
        Frame {
            x0,
            y0,
            width,
            height,
            data: vec![level; width as usize * height as usize],
        }
    }

    /// The gray level at camera-image pixel `(x, y)`, if it lies in this region.
    pub fn get(&self, x: u32, y: u32) -> Option<u8> {
        if x >= self.x0 && y >= self.y0 && x < self.x0 + self.width && y < self.y0 + self.height {
            Some(self.data[((y - self.y0) * self.width + (x - self.x0)) as usize])
        } else {
            None
        }
    }

    /// Whether `data` has `width * height` entries.
    pub fn is_consistent(&self) -> bool {
        self.data.len() == self.width as usize * self.height as usize
    }

    /// Write the region as an 8-bit grayscale PNG.
    pub fn save_png(&self, path: impl AsRef<Path>) -> std::io::Result<()> {
        if !self.is_consistent() {
            return Err(std::io::Error::other("frame data does not match its size"));
        }
        image::save_buffer(
            path.as_ref(),
            &self.data,
            self.width,
            self.height,
            image::ExtendedColorType::L8,
        )
        .map_err(std::io::Error::other)
    }
}

/// Write a frame as an 8-bit grayscale PNG (same as [`Frame::save_png`]).
pub fn save_png(frame: &Frame, path: impl AsRef<Path>) -> std::io::Result<()> {
    frame.save_png(path)
}

/// Inclusive pixel rectangle `[x_min, x_max] x [y_min, y_max]` in camera-image coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Rect {
    pub x_min: u32,
    pub y_min: u32,
    pub x_max: u32,
    pub y_max: u32,
}

impl Rect {
    fn touches(&self, o: &Rect) -> bool {
        self.x_min <= o.x_max + 1
            && o.x_min <= self.x_max + 1
            && self.y_min <= o.y_max + 1
            && o.y_min <= self.y_max + 1
    }

    /// The rectangle grown by `by` pixels on every side, clipped to a `width x height` image.
    pub fn grown(&self, by: u32, width: u32, height: u32) -> Rect {
        Rect {
            x_min: self.x_min.saturating_sub(by),
            y_min: self.y_min.saturating_sub(by),
            x_max: (self.x_max + by).min(width.saturating_sub(1)),
            y_max: (self.y_max + by).min(height.saturating_sub(1)),
        }
    }

    fn union(&self, o: &Rect) -> Rect {
        Rect {
            x_min: self.x_min.min(o.x_min),
            y_min: self.y_min.min(o.y_min),
            x_max: self.x_max.max(o.x_max),
            y_max: self.y_max.max(o.y_max),
        }
    }
}

/// Merge touching or overlapping rectangles until all are disjoint.
pub(crate) fn merge_rects(mut rects: Vec<Rect>) -> Vec<Rect> {
    loop {
        let mut merged = false;
        'outer: for i in 0..rects.len() {
            for j in i + 1..rects.len() {
                if rects[i].touches(&rects[j]) {
                    let u = rects[i].union(&rects[j]);
                    rects[i] = u;
                    rects.swap_remove(j);
                    merged = true;
                    break 'outer;
                }
            }
        }
        if !merged {
            return rects;
        }
    }
}
