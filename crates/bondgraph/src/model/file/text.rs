//! The text of a file from its bytes, for every file bondkit reads.

use crate::error::{Error, Result};

/// The UTF-8 byte-order mark, which some editors write at the start of a file.
const BYTE_ORDER_MARK: &str = "\u{feff}";

/// A file's bytes as text: UTF-8, with a leading byte-order mark dropped so
/// that line and column count from the first character a user sees.
///
/// # Errors
/// [`Error::NotUtf8`] at the line and column of the first byte that is not
/// part of valid UTF-8.
pub fn text_from_bytes(bytes: Vec<u8>) -> Result<String> {
    match String::from_utf8(bytes) {
        Ok(text) => Ok(match text.strip_prefix(BYTE_ORDER_MARK) {
            Some(rest) => rest.to_string(),
            None => text,
        }),
        Err(e) => {
            let bytes = e.as_bytes();
            let valid = e.utf8_error().valid_up_to();
            // Everything before `valid` is UTF-8, so it can be counted in characters.
            let before = std::str::from_utf8(&bytes[..valid]).unwrap_or_default();
            let before = before.strip_prefix(BYTE_ORDER_MARK).unwrap_or(before);
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            Err(Error::NotUtf8 {
                line,
                column,
                byte: bytes[valid],
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_byte_order_mark_is_dropped_and_nothing_else() {
        let text = text_from_bytes(b"\xef\xbb\xbf(a)\n".to_vec()).unwrap();
        assert_eq!(text, "(a)\n");
        assert_eq!(
            text_from_bytes(b"(\xef\xbb\xbf)".to_vec()).unwrap(),
            "(\u{feff})"
        );
    }

    #[test]
    fn the_first_bad_byte_is_located_in_characters() {
        // Line 2, after `é` (two bytes, one character) and `x`.
        let e = text_from_bytes(b"(\n\xc3\xa9x\xff y)".to_vec()).unwrap_err();
        assert_eq!(
            e,
            Error::NotUtf8 {
                line: 2,
                column: 3,
                byte: 0xff
            }
        );
        let e = text_from_bytes(b"\xef\xbb\xbf\x80".to_vec()).unwrap_err();
        assert_eq!(
            e,
            Error::NotUtf8 {
                line: 1,
                column: 1,
                byte: 0x80
            }
        );
    }
}
