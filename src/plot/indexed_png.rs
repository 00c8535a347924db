//! Writing a drawn RGB sheet as an indexed (palette) PNG: line plots use few colours, and
//! a palette file is about a fifth of the RGB one, which matters for figures kept in git.

use std::collections::HashMap;
use std::path::Path;

use super::DrawError;

type Rgb = [u8; 3];

/// The palette (at most 256 colours: the most frequent) and each pixel's index; colours
/// beyond the 256th (rare antialiasing shades) map to the nearest palette entry.
fn quantize(pixels: &[u8]) -> (Vec<Rgb>, Vec<u8>) {
    let mut counts: HashMap<Rgb, usize> = HashMap::new();
    for p in pixels.chunks_exact(3) {
        *counts.entry([p[0], p[1], p[2]]).or_default() += 1;
    }
    let mut by_count: Vec<(Rgb, usize)> = counts.into_iter().collect();
    by_count.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let palette: Vec<Rgb> = by_count.iter().take(256).map(|c| c.0).collect();
    let mut index: HashMap<Rgb, u8> = palette
        .iter()
        .enumerate()
        .map(|(i, &c)| (c, i as u8))
        .collect();
    let distance = |a: Rgb, b: Rgb| {
        (0..3)
            .map(|k| (a[k] as i32 - b[k] as i32).pow(2))
            .sum::<i32>()
    };
    let indices = pixels
        .chunks_exact(3)
        .map(|p| {
            let c = [p[0], p[1], p[2]];
            *index.entry(c).or_insert_with(|| {
                (0..palette.len())
                    .min_by_key(|&i| distance(palette[i], c))
                    .unwrap_or(0) as u8
            })
        })
        .collect();
    (palette, indices)
}

/// Writes `pixels` (RGB, row-major) as an indexed PNG.
pub fn write_indexed(path: &Path, width: u32, height: u32, pixels: &[u8]) -> Result<(), DrawError> {
    let fail = |e: &dyn std::fmt::Display| DrawError {
        path: path.to_path_buf(),
        why: e.to_string(),
    };
    let (palette, indices) = quantize(pixels);
    let file = std::fs::File::create(path).map_err(|e| fail(&e))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Indexed);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_palette(palette.concat());
    encoder.set_compression(png::Compression::Best);
    let mut writer = encoder.write_header().map_err(|e| fail(&e))?;
    writer.write_image_data(&indices).map_err(|e| fail(&e))?;
    writer.finish().map_err(|e| fail(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_colours_are_kept_exactly_and_many_map_to_the_nearest() {
        let pixels = [255, 255, 255, 0, 0, 0, 255, 255, 255];
        let (palette, indices) = quantize(&pixels);
        assert_eq!(palette, vec![[255, 255, 255], [0, 0, 0]]);
        assert_eq!(indices, vec![0, 1, 0]);
        // 300 distinct shades (each once, grey g repeated g % 7 + 1 times for an order):
        // every pixel maps to an entry within a few levels of its own colour.
        let mut many = Vec::new();
        for g in 0..300u32 {
            for _ in 0..(g % 7 + 1) {
                many.extend([(g % 256) as u8, (g / 2) as u8, 0]);
            }
        }
        let (palette, indices) = quantize(&many);
        assert_eq!(palette.len(), 256);
        for (p, &i) in many.chunks_exact(3).zip(&indices) {
            let e = palette[i as usize];
            let d: i32 = (0..3).map(|k| (e[k] as i32 - p[k] as i32).abs()).sum();
            assert!(d <= 4, "{p:?} → {e:?}");
        }
    }
}
