//! Box colours for plots: a CSS colour name from a short list, or `#rrggbb`.

/// The colour names a cell file may use, with their CSS RGB values.
pub const COLOUR_NAMES: &[(&str, [u8; 3])] = &[
    ("black", [0, 0, 0]),
    ("white", [255, 255, 255]),
    ("grey", [128, 128, 128]),
    ("gray", [128, 128, 128]),
    ("lightgrey", [211, 211, 211]),
    ("darkgrey", [169, 169, 169]),
    ("silver", [192, 192, 192]),
    ("red", [255, 0, 0]),
    ("maroon", [128, 0, 0]),
    ("orange", [255, 165, 0]),
    ("gold", [255, 215, 0]),
    ("yellow", [255, 255, 0]),
    ("olive", [128, 128, 0]),
    ("lime", [0, 255, 0]),
    ("green", [0, 128, 0]),
    ("teal", [0, 128, 128]),
    ("cyan", [0, 255, 255]),
    ("blue", [0, 0, 255]),
    ("navy", [0, 0, 128]),
    ("purple", [128, 0, 128]),
    ("magenta", [255, 0, 255]),
    ("pink", [255, 192, 203]),
    ("brown", [165, 42, 42]),
    ("tan", [210, 180, 140]),
    ("beige", [245, 245, 220]),
];

/// The colour of a box whose file gives none.
pub const DEFAULT_COLOUR: &str = "grey";

/// The RGB value of a colour as a cell file writes it (a name of [`COLOUR_NAMES`], any case, or
/// `#rrggbb`); `None` when it is neither.
pub fn colour_rgb(colour: &str) -> Option<[u8; 3]> {
    if let Some(hex) = colour.strip_prefix('#') {
        if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
            return None;
        }
        let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
        return Some([byte(0)?, byte(2)?, byte(4)?]);
    }
    COLOUR_NAMES
        .iter()
        .find(|(name, _)| name.eq_ignore_ascii_case(colour))
        .map(|(_, rgb)| *rgb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_hex_give_css_values() {
        // CSS Color Module Level 4 named colours.
        assert_eq!(colour_rgb("Orange"), Some([255, 165, 0]));
        assert_eq!(colour_rgb("#1f77b4"), Some([0x1f, 0x77, 0xb4]));
        assert_eq!(colour_rgb(DEFAULT_COLOUR), Some([128, 128, 128]));
    }

    #[test]
    fn malformed_colours_are_rejected() {
        assert_eq!(colour_rgb("#12345"), None);
        assert_eq!(colour_rgb("#gg0000"), None);
        assert_eq!(colour_rgb("reddish"), None);
    }
}
