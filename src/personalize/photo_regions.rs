//! Which parts of a photo may go into the texture: the person's skin and hair
//! do; the background and the clothing never do.
//!
//! The photo is reduced to at most [`WORK_SIDE`] pixels a side and split with
//! the encoder's segmentation (`encoder::segment`): background from the image
//! border, skin by its chroma within the foreground. The rest of the
//! foreground is hair above the chin's height and clothing below it. This
//! module only classifies pixels; the texture decides what to do with them.

use crate::encoder::raster::Rgb;
use crate::encoder::segment::{self, Mask};
use glam::Vec2;
use image::RgbaImage;

/// Longest side of the classified image (pixels).
pub const WORK_SIDE: u32 = 320;

/// Cells of the reduced grid dropped along the person's outline, where a
/// cell holds both the person and the backdrop.
const EDGE_CELLS: usize = 2;

/// Below this share of person pixels the segmentation is not trusted.
const MIN_PERSON_SHARE: f32 = 0.04;

/// What a photo pixel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelClass {
    Background,
    Skin,
    Hair,
    Clothing,
}

impl PixelClass {
    /// Whether the pixel may be copied into the texture.
    pub fn is_person(self) -> bool {
        matches!(self, PixelClass::Skin | PixelClass::Hair)
    }
}

/// A photo's pixels classified on a reduced grid.
#[derive(Clone, Debug)]
pub struct PhotoRegions {
    w: usize,
    h: usize,
    /// Photo pixels per grid cell.
    factor: f32,
    classes: Vec<PixelClass>,
}

impl PhotoRegions {
    /// Classifies `photo`. `chin_y` is the chin's height in photo pixels
    /// (origin top-left): non-skin foreground below it is clothing.
    /// `right_side_rows` is the share of the right border that is surely
    /// background (0.6 for a frontal portrait, 0.95 for a right-facing profile).
    pub fn classify(photo: &RgbaImage, chin_y: f32, right_side_rows: f32) -> PhotoRegions {
        let factor = photo.width().max(photo.height()).div_ceil(WORK_SIDE).max(1);
        let rgb = reduce(photo, factor as usize);
        let bg = segment::background(&rgb, right_side_rows);
        // The outline's cells mix person and backdrop: drop them.
        let fg = erode(&segment::foreground(&bg), EDGE_CELLS);
        let skin = segment::skin(&rgb, &fg);
        let (w, h) = (rgb.w(), rgb.h());
        let chin_row = chin_y / factor as f32;
        let classes = (0..w * h)
            .map(|i| {
                if !fg.data[i] {
                    PixelClass::Background
                } else if skin.data[i] {
                    PixelClass::Skin
                } else if ((i / w) as f32) < chin_row {
                    PixelClass::Hair
                } else {
                    PixelClass::Clothing
                }
            })
            .collect();
        let mut regions = PhotoRegions {
            w,
            h,
            factor: factor as f32,
            classes,
        };
        if regions.share(PixelClass::Skin) + regions.share(PixelClass::Hair) < MIN_PERSON_SHARE {
            // Nothing like a person against a backdrop (a drawing, a test
            // card, a face filling the frame): keep every pixel.
            regions.classes.fill(PixelClass::Skin);
        }
        regions
    }

    /// The class at photo pixel `px` (outside the photo: background).
    pub fn at(&self, px: Vec2) -> PixelClass {
        let (x, y) = (px.x / self.factor, px.y / self.factor);
        if !(x >= 0.0 && y >= 0.0) || x >= self.w as f32 || y >= self.h as f32 {
            return PixelClass::Background;
        }
        self.classes[y as usize * self.w + x as usize]
    }

    /// Share of the grid in class `c`.
    pub fn share(&self, c: PixelClass) -> f32 {
        self.classes.iter().filter(|k| **k == c).count() as f32 / self.classes.len().max(1) as f32
    }
}

/// `mask` shrunk by `r` cells: a cell stays only if every cell within the
/// (2r+1)² square round it is set (separable running minimum).
fn erode(mask: &Mask, r: usize) -> Mask {
    let (w, h) = (mask.w, mask.h);
    let mut rows = Mask::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let (lo, hi) = (x.saturating_sub(r), (x + r).min(w - 1));
            rows.data[y * w + x] = (lo..=hi).all(|xx| mask.data[y * w + xx]);
        }
    }
    let mut out = Mask::new(w, h);
    for y in 0..h {
        let (lo, hi) = (y.saturating_sub(r), (y + r).min(h - 1));
        for x in 0..w {
            out.data[y * w + x] = (lo..=hi).all(|yy| rows.data[yy * w + x]);
        }
    }
    out
}

/// Box-reduces an RGBA image by an integer factor into colour planes.
fn reduce(photo: &RgbaImage, f: usize) -> Rgb {
    let (pw, ph) = (photo.width() as usize, photo.height() as usize);
    let (w, h) = ((pw / f).max(1), (ph / f).max(1));
    let mut rgb = Rgb::new(w, h);
    let raw = photo.as_raw();
    for y in 0..h {
        for x in 0..w {
            let mut s = [0u32; 3];
            let mut k = 0u32;
            for yy in y * f..((y + 1) * f).min(ph) {
                for xx in x * f..((x + 1) * f).min(pw) {
                    let p = (yy * pw + xx) * 4;
                    for c in 0..3 {
                        s[c] += u32::from(raw[p + c]);
                    }
                    k += 1;
                }
            }
            let i = y * w + x;
            let k = k.max(1) as f32;
            rgb.r.data[i] = s[0] as f32 / k;
            rgb.g.data[i] = s[1] as f32 / k;
            rgb.b.data[i] = s[2] as f32 / k;
        }
    }
    rgb
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    /// A grey backdrop, a skin-coloured face, dark hair above it and a white
    /// shirt below the chin.
    fn portrait() -> RgbaImage {
        RgbaImage::from_fn(400, 400, |x, y| {
            let (dx, dy) = (x as f32 - 200.0, y as f32 - 180.0);
            let in_head = (dx / 90.0).powi(2) + (dy / 120.0).powi(2) < 1.0;
            if in_head && y < 110 {
                Rgba([25, 20, 18, 255])
            } else if in_head || (y >= 280 && (180..220).contains(&x)) {
                Rgba([205, 150, 125, 255])
            } else if y >= 320 && (90..310).contains(&x) {
                Rgba([245, 245, 245, 255])
            } else {
                Rgba([120, 125, 130, 255])
            }
        })
    }

    #[test]
    fn skin_hair_clothing_and_background_are_told_apart() {
        let r = PhotoRegions::classify(&portrait(), 300.0, 0.6);
        assert_eq!(r.at(Vec2::new(200.0, 200.0)), PixelClass::Skin);
        assert_eq!(r.at(Vec2::new(200.0, 80.0)), PixelClass::Hair);
        assert_eq!(r.at(Vec2::new(120.0, 370.0)), PixelClass::Clothing);
        assert_eq!(r.at(Vec2::new(20.0, 20.0)), PixelClass::Background);
        assert_eq!(r.at(Vec2::new(-5.0, 20.0)), PixelClass::Background);
        assert!(!PixelClass::Clothing.is_person() && PixelClass::Hair.is_person());
    }

    #[test]
    fn a_photo_with_no_person_in_it_keeps_every_pixel() {
        let flat = RgbaImage::from_pixel(200, 150, Rgba([90, 120, 200, 255]));
        let r = PhotoRegions::classify(&flat, 100.0, 0.6);
        assert_eq!(r.share(PixelClass::Skin), 1.0);
    }
}
