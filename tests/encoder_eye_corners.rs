//! The second corner measurements ([`mimic::encoder::eye_corners`]) on drawn
//! eyes: a lash line running on past the outer corner must not carry the
//! sclera-wedge tip with it, a corner already inside stays put, a lid line
//! bending down past the template's inner corner is followed to its end, and
//! a patch without an eye gives no measurement.

use mimic::encoder::eye_corners::{lid_line_end, sclera_tip};
use mimic::encoder::eye_template::EyeFit;
use mimic::encoder::raster::Plane;

/// Skin 150 with an almond of sclera (corners at x = 38 and 82, y = 40), an
/// iris of radius 8 at (60, 40), dark lid lines 3 px thick along the almond's
/// top and bottom that meet at the corners and, with `flick`, the upper lash
/// line running on 14 px past the right corner.
fn drawn_eye(flick: bool) -> Plane {
    let (w, h) = (130usize, 80usize);
    let mut p = Plane::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let (dx, dy) = (x as f32 - 60.0, y as f32 - 40.0);
            let shape = (1.0 - (dx / 22.0).powi(2)).max(0.0);
            let (top, bottom) = (-10.0 * shape, 8.0 * shape);
            let inside = dx.abs() < 22.0;
            let in_eye = inside && dy > top && dy < bottom;
            let on_lids = dx.abs() < 23.0 && dy > top - 3.0 && dy < bottom + 3.0;
            let on_flick =
                flick && (22.0..36.0).contains(&dx) && (dy + 0.2 * (dx - 22.0)).abs() < 1.5;
            let iris = (dx * dx + dy * dy).sqrt() < 8.0;
            p.data[y * w + x] = if in_eye && iris {
                35.0
            } else if in_eye {
                220.0
            } else if on_lids || on_flick {
                40.0
            } else {
                150.0
            };
        }
    }
    p
}

/// The valley image as the frontal pipeline makes it: local mean minus gray.
fn valley(p: &Plane) -> Plane {
    let local = p.box_blur(6);
    let mut v = p.clone();
    for (x, m) in v.data.iter_mut().zip(&local.data) {
        *x = (m - *x).max(0.0);
    }
    v
}

/// A template fit with the right corner at x and the upper lid apex at y.
fn fit_with_right_corner(x: f32, lid_y: f32) -> EyeFit {
    EyeFit {
        pupil: [60.0, 40.0],
        iris_radius: 8.0,
        corner_left: [38.0, 40.0],
        corner_right: [x, 40.0],
        upper_lid: [60.0, lid_y],
        lower_lid: [60.0, 48.0],
        quality: 0.5,
    }
}

#[test]
fn the_tip_ends_at_the_drawn_corner_not_the_lash_flick() {
    let v = valley(&drawn_eye(true));
    // A template that followed the flick out to x = 94.
    let fit = fit_with_right_corner(94.0, 30.0);
    let tip = sclera_tip(&v, &fit, 0.0, true).expect("sclera is visible");
    assert!((tip[0] - 82.0).abs() <= 3.0, "{tip:?}");
    assert!((tip[1] - 40.0).abs() <= 3.0, "{tip:?}");
}

#[test]
fn a_corner_inside_the_wedge_is_not_moved_outward() {
    let v = valley(&drawn_eye(false));
    // A template a little short of the drawn corner (its parabola is
    // steeper to reach the lid line).
    let fit = fit_with_right_corner(80.0, 28.0);
    let tip = sclera_tip(&v, &fit, 0.0, true).expect("sclera is visible");
    assert!(tip[0] <= 80.6, "{tip:?}");
}

#[test]
fn no_white_of_the_eye_means_no_measurement() {
    let flat = Plane::new(130, 80);
    assert_eq!(
        sclera_tip(&flat, &fit_with_right_corner(82.0, 30.0), 0.0, true),
        None
    );
}

#[test]
fn the_inner_corner_follows_the_lid_line_down_to_its_end() {
    // Skin with a dark lid line along y = 40 up to the template's inner
    // corner at x = 40, then bending down to end at (35, 45).
    let (w, h) = (130usize, 80usize);
    let mut p = Plane::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let (xf, yf) = (x as f32, y as f32);
            let along = (40.0..80.0).contains(&xf) && (yf - 40.0).abs() < 1.5;
            let bend = (35.0..40.0).contains(&xf) && (yf - (40.0 + (40.0 - xf))).abs() < 1.5;
            p.data[y * w + x] = if along || bend { 40.0 } else { 150.0 };
        }
    }
    let v = valley(&p);
    let mut fit = fit_with_right_corner(82.0, 30.0);
    fit.corner_left = [40.0, 40.0];
    let end = lid_line_end(&v, &fit, 0.0, false).expect("the lid line is visible");
    assert!(
        (end[0] - 35.0).abs() <= 1.5 && (end[1] - 45.0).abs() <= 1.5,
        "{end:?}"
    );
    let flat = Plane::new(130, 80);
    assert_eq!(lid_line_end(&flat, &fit, 0.0, false), None);
}
