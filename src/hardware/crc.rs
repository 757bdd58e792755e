//! CRC-32 as in IEEE 802.3 (and zlib, PNG): reflected polynomial 0xEDB88320, initial value and
//! final XOR 0xFFFFFFFF (CRC-32/ISO-HDLC), computed by the `crc32fast` crate.
//!
//! For frames of this protocol's size (at most 96 bytes = 768 bits) the IEEE polynomial has a
//! Hamming distance of at least 5: every error of up to four flipped bits, and every burst of up
//! to 32 bits, is detected.

/// CRC-32 (IEEE 802.3) of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

#[cfg(test)]
mod tests {
    use super::crc32;

    #[test]
    fn standard_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
        assert_eq!(crc32(b"a"), 0xE8B7_BE43);
    }
}
