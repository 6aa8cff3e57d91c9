//! A small software rasteriser for pictures of meshes: a z-buffer over an orthographic view,
//! flat-shaded faces in given colours. It draws the batch report's thumbnails in a few
//! milliseconds for meshes of any size, where a plotting library takes seconds and memory
//! in proportion to the faces.

use crate::{Error, Mesh, Result};

/// The view and size of a picture.
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// Picture width in pixels.
    pub width: usize,
    /// Picture height in pixels.
    pub height: usize,
    /// The camera's height above the x-y plane, in degrees (as a plot's elevation).
    pub elevation: f64,
    /// The camera's angle about the z axis, in degrees (as a plot's azimuth).
    pub azimuth: f64,
}

/// Draws `mesh` seen from `view` into an RGB picture (`height` rows of `width` pixels,
/// row-major, 3 bytes a pixel) on a white ground: the mesh's bounding box fills the picture
/// with a margin, each face is flat-shaded in its `face_colors` entry by a light over the
/// camera's shoulder (two-sided, so faces of either orientation are lit), and the nearest
/// face wins each pixel. Each pixel averages a 2×2 grid of samples.
///
/// ```
/// use holefill::{render_faces, Mesh, View};
/// // a unit square of two red triangles, seen from above
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [0, 2, 3]],
/// ).unwrap();
/// let view = View { width: 32, height: 32, elevation: 90.0, azimuth: 0.0 };
/// let picture = render_faces(&mesh, &[[255, 0, 0]; 2], view).unwrap();
/// assert_eq!(picture.len(), 32 * 32 * 3);
/// let pixel = |x: usize, y: usize| picture[3 * (32 * y + x)..3 * (32 * y + x) + 3].to_vec();
/// assert_eq!(pixel(0, 0), [255, 255, 255]); // the white ground in the margin
/// let inside = pixel(16, 8); // off both diagonals of the square
/// assert!(inside[0] > 0 && inside[0] < 255 && inside[1] == 0 && inside[2] == 0); // red, shaded
/// ```
pub fn render_faces(mesh: &Mesh, face_colors: &[[u8; 3]], view: View) -> Result<Vec<u8>> {
    if face_colors.len() != mesh.triangles.len() {
        return Err(Error::InvalidOption {
            name: "face_colors",
            reason: format!("{} colours for {} faces", face_colors.len(), mesh.triangles.len()),
        });
    }
    if view.width == 0 || view.height == 0 || view.width * view.height > 1 << 26 {
        return Err(Error::InvalidOption {
            name: "size",
            reason: format!("{}x{} pixels is out of range (1 to 2^26 pixels)", view.width, view.height),
        });
    }
    let (el, az) = (view.elevation.to_radians(), view.azimuth.to_radians());
    let toward_camera = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
    let right = [-az.sin(), az.cos(), 0.0];
    let up = [-el.sin() * az.cos(), -el.sin() * az.sin(), el.cos()];
    let light = normalized([0.3 * right[0] + 0.5 * up[0] + 0.8 * toward_camera[0],
        0.3 * right[1] + 0.5 * up[1] + 0.8 * toward_camera[1],
        0.3 * right[2] + 0.5 * up[2] + 0.8 * toward_camera[2]]);

    // view coordinates: (x right, y up, depth toward the camera)
    let projected: Vec<[f64; 3]> =
        mesh.positions.iter().map(|p| [dot(*p, right), dot(*p, up), dot(*p, toward_camera)]).collect();
    let (w, h) = (2 * view.width, 2 * view.height);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for t in &mesh.triangles {
        for &i in t {
            let p = projected[i as usize];
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    let mut samples = vec![[255u8; 3]; w * h];
    if lo[0] <= hi[0] {
        let extent = [hi[0] - lo[0], hi[1] - lo[1]];
        let floor = (extent[0].max(extent[1]) * 1e-9).max(f64::MIN_POSITIVE);
        let scale = 0.9 * (w as f64 / extent[0].max(floor)).min(h as f64 / extent[1].max(floor));
        let (cx, cy) = ((lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0);
        let to_pixel = |p: [f64; 3]| -> [f64; 3] {
            [w as f64 / 2.0 + (p[0] - cx) * scale, h as f64 / 2.0 - (p[1] - cy) * scale, p[2]]
        };
        let mut depth = vec![f64::NEG_INFINITY; w * h];
        for (t, color) in mesh.triangles.iter().zip(face_colors) {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let normal = cross(sub(b, a), sub(c, a));
            let length = dot(normal, normal).sqrt();
            let lit = if length > 0.0 { (dot(normal, light) / length).abs() } else { 0.0 };
            let shade = 0.35 + 0.65 * lit;
            let shaded = color.map(|c| (c as f64 * shade).round().clamp(0.0, 255.0) as u8);
            let corners = t.map(|i| to_pixel(projected[i as usize]));
            fill_triangle(&corners, shaded, w, h, &mut depth, &mut samples);
        }
    }
    let mut picture = Vec::with_capacity(view.width * view.height * 3);
    for y in 0..view.height {
        for x in 0..view.width {
            for channel in 0..3 {
                let sum: u32 = [(0, 0), (1, 0), (0, 1), (1, 1)]
                    .iter()
                    .map(|&(dx, dy)| samples[(2 * y + dy) * w + 2 * x + dx][channel] as u32)
                    .sum();
                picture.push(((sum + 2) / 4) as u8);
            }
        }
    }
    Ok(picture)
}

/// Writes `color` into every sample whose centre lies in the triangle `corners` (pixel x, y
/// and depth) and is nearer than what the sample holds.
fn fill_triangle(corners: &[[f64; 3]; 3], color: [u8; 3], w: usize, h: usize, depth: &mut [f64], samples: &mut [[u8; 3]]) {
    let [a, b, c] = *corners;
    let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if !(area.abs() > 1e-12) {
        return;
    }
    let x0 = a[0].min(b[0]).min(c[0]).floor().max(0.0) as usize;
    let y0 = a[1].min(b[1]).min(c[1]).floor().max(0.0) as usize;
    let x1 = (a[0].max(b[0]).max(c[0]).ceil().max(0.0) as usize).min(w);
    let y1 = (a[1].max(b[1]).max(c[1]).ceil().max(0.0) as usize).min(h);
    // barycentric weights are affine in the sample position: start each row at x0 and step
    let inverse = 1.0 / area;
    let weights = |p: [f64; 3], q: [f64; 3]| {
        let step = (p[1] - q[1]) * inverse;
        let at = move |x: f64, y: f64| ((q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0])) * inverse;
        (at, step)
    };
    let (wa_at, dwa) = weights(b, c);
    let (wb_at, dwb) = weights(c, a);
    let (wc_at, dwc) = weights(a, b);
    for y in y0..y1 {
        let (sx, sy) = (x0 as f64 + 0.5, y as f64 + 0.5);
        let (mut wa, mut wb, mut wc) = (wa_at(sx, sy), wb_at(sx, sy), wc_at(sx, sy));
        let row = y * w;
        for x in x0..x1 {
            if wa >= 0.0 && wb >= 0.0 && wc >= 0.0 {
                let z = wa * a[2] + wb * b[2] + wc * c[2];
                let at = row + x;
                if z > depth[at] {
                    depth[at] = z;
                    samples[at] = color;
                }
            }
            wa += dwa;
            wb += dwb;
            wc += dwc;
        }
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn normalized(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(width: usize, height: usize) -> View {
        View { width, height, elevation: 90.0, azimuth: -90.0 }
    }

    #[test]
    fn a_square_seen_from_above_covers_the_middle_and_leaves_the_margin_white() {
        let mesh = Mesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        let picture = render_faces(&mesh, &[[200, 0, 0], [200, 0, 0]], view(20, 20)).unwrap();
        assert_eq!(picture.len(), 20 * 20 * 3);
        let pixel = |x: usize, y: usize| &picture[(y * 20 + x) * 3..(y * 20 + x) * 3 + 3];
        assert_eq!(pixel(10, 10)[1], 0, "the middle is the red square");
        assert!(pixel(10, 10)[0] > 150, "lit from the camera's side: {:?}", pixel(10, 10));
        assert_eq!(pixel(0, 0), &[255, 255, 255], "the margin stays white");
    }

    #[test]
    fn the_nearer_face_wins() {
        // two squares seen from above (+z), the red one higher up
        let square = |z: f64| vec![[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]];
        let mut positions = square(0.0);
        positions.extend(square(1.0));
        let mesh = Mesh::new(positions, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]]).unwrap();
        let blue_low = [[0, 0, 200], [0, 0, 200], [200, 0, 0], [200, 0, 0]];
        let picture = render_faces(&mesh, &blue_low, view(10, 10)).unwrap();
        let middle = &picture[(5 * 10 + 5) * 3..(5 * 10 + 5) * 3 + 3];
        assert!(middle[0] > 100 && middle[2] == 0, "{middle:?}");
    }

    #[test]
    fn wrong_colour_count_or_size_is_an_error() {
        let mesh = Mesh::new(vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]).unwrap();
        assert!(render_faces(&mesh, &[], view(4, 4)).is_err());
        assert!(render_faces(&mesh, &[[0; 3]], view(0, 4)).is_err());
    }
}
