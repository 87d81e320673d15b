//! A ratatui buffer as an SVG picture (the README's screenshot of the pendant, drawn from a
//! `TestBackend` buffer): each cell's background as a rectangle, its character as text in a
//! monospace font, except the canvas's Braille dots (drawn as dots) and the box-drawing lines
//! of the borders (drawn as lines), so the picture does not depend on the fonts of whoever
//! views it.

use std::fmt::Write;

use ratatui::buffer::Buffer;
use ratatui::style::Color;

/// Cell width and height in the picture, px.
const CELL_W: f64 = 8.0;
const CELL_H: f64 = 16.0;

const BACKGROUND: &str = "#1e1e1e";
const FOREGROUND: &str = "#d4d4d4";

/// The buffer as an SVG document.
pub fn buffer_svg(buffer: &Buffer) -> String {
    let area = buffer.area;
    let width = f64::from(area.width) * CELL_W;
    let height = f64::from(area.height) * CELL_H;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="DejaVu Sans Mono, Menlo, Consolas, monospace" font-size="13">"#
    );
    let _ = writeln!(
        out,
        r#"<rect width="{width}" height="{height}" fill="{BACKGROUND}"/>"#
    );
    for y in 0..area.height {
        for x in 0..area.width {
            let cell = &buffer[(area.x + x, area.y + y)];
            let (px, py) = (f64::from(x) * CELL_W, f64::from(y) * CELL_H);
            let (mut fg, mut bg) = (cell.fg, cell.bg);
            if cell.modifier.contains(ratatui::style::Modifier::REVERSED) {
                std::mem::swap(&mut fg, &mut bg);
            }
            if let Some(bg) = colour(bg) {
                let _ = writeln!(
                    out,
                    r#"<rect x="{px}" y="{py}" width="{CELL_W}" height="{CELL_H}" fill="{bg}"/>"#
                );
            }
            let fg = colour(fg).unwrap_or_else(|| FOREGROUND.to_string());
            let symbol = cell.symbol();
            let Some(c) = symbol.chars().next() else {
                continue;
            };
            if c == ' ' {
                continue;
            }
            if let Some(dots) = braille(c) {
                for (dx, dy) in dots {
                    let cx = px + CELL_W * (0.25 + 0.5 * f64::from(dx));
                    let cy = py + CELL_H * (0.125 + 0.25 * f64::from(dy));
                    let _ = writeln!(out, r#"<circle cx="{cx}" cy="{cy}" r="1.2" fill="{fg}"/>"#);
                }
            } else if let Some(segments) = box_lines(c) {
                let (mx, my) = (px + CELL_W / 2.0, py + CELL_H / 2.0);
                for (ax, ay, bx, by) in segments {
                    let _ = writeln!(
                        out,
                        r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{fg}" stroke-width="1"/>"#,
                        mx + ax * CELL_W / 2.0,
                        my + ay * CELL_H / 2.0,
                        mx + bx * CELL_W / 2.0,
                        my + by * CELL_H / 2.0
                    );
                }
            } else {
                let bold = if cell.modifier.contains(ratatui::style::Modifier::BOLD) {
                    r#" font-weight="bold""#
                } else {
                    ""
                };
                let _ = writeln!(
                    out,
                    r#"<text x="{px}" y="{}" fill="{fg}"{bold}>{}</text>"#,
                    py + CELL_H * 0.78,
                    escape(symbol)
                );
            }
        }
    }
    out.push_str("</svg>\n");
    out
}

/// The dots (column 0–1, row 0–3) of a Braille pattern character.
fn braille(c: char) -> Option<Vec<(u8, u8)>> {
    let bits = u32::from(c).checked_sub(0x2800).filter(|&b| b < 256)?;
    const DOTS: [(u8, u8); 8] = [
        (0, 0),
        (0, 1),
        (0, 2),
        (1, 0),
        (1, 1),
        (1, 2),
        (0, 3),
        (1, 3),
    ];
    Some(
        (0..8)
            .filter(|i| bits & (1 << i) != 0)
            .map(|i| DOTS[i])
            .collect(),
    )
}

/// The segments of a box-drawing character, in half-cell units from the cell's centre.
fn box_lines(c: char) -> Option<Vec<(f64, f64, f64, f64)>> {
    let (l, r, u, d) = ((-1.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.0, 1.0));
    let arms: &[(f64, f64)] = match c {
        '─' => &[l, r],
        '│' => &[u, d],
        '┌' => &[r, d],
        '┐' => &[l, d],
        '└' => &[r, u],
        '┘' => &[l, u],
        '├' => &[u, d, r],
        '┤' => &[u, d, l],
        '┬' => &[l, r, d],
        '┴' => &[l, r, u],
        '┼' => &[l, r, u, d],
        _ => return None,
    };
    Some(arms.iter().map(|&(x, y)| (0.0, 0.0, x, y)).collect())
}

fn colour(colour: Color) -> Option<String> {
    let rgb = match colour {
        Color::Reset => return None,
        Color::Black => [0, 0, 0],
        Color::Red => [205, 49, 49],
        Color::Green => [13, 188, 121],
        Color::Yellow => [229, 229, 16],
        Color::Blue => [36, 114, 200],
        Color::Magenta => [188, 63, 188],
        Color::Cyan => [17, 168, 205],
        Color::Gray => [160, 160, 160],
        Color::DarkGray => [102, 102, 102],
        Color::LightRed => [241, 76, 76],
        Color::LightGreen => [35, 209, 139],
        Color::LightYellow => [245, 245, 67],
        Color::LightBlue => [59, 142, 234],
        Color::LightMagenta => [214, 112, 214],
        Color::LightCyan => [41, 184, 219],
        Color::White => [229, 229, 229],
        Color::Rgb(r, g, b) => [r, g, b],
        Color::Indexed(i) => [i, i, i],
    };
    Some(format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2]))
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn braille_dots_follow_the_unicode_numbering() {
        // U+2801 is dot 1 (top left), U+2808 dot 4 (top right), U+2840 dot 7 (bottom left),
        // U+28FF all eight.
        assert_eq!(braille('\u{2801}'), Some(vec![(0, 0)]));
        assert_eq!(braille('\u{2808}'), Some(vec![(1, 0)]));
        assert_eq!(braille('\u{2840}'), Some(vec![(0, 3)]));
        assert_eq!(braille('\u{28FF}').unwrap().len(), 8);
        assert_eq!(braille('a'), None);
    }
}
