//! CRC-32 (IEEE 802.3, reflected polynomial `0xEDB88320`, initial value and final XOR
//! `0xFFFFFFFF`: the checksum of zlib, PNG and Ethernet), hand-written: twenty lines with a
//! table built at compile time, checked against the standard test vector
//! (`crc32(b"123456789") == 0xCBF43926`), instead of a dependency for one function. A frame is
//! under 200 bytes, so a byte-wise table is fast enough (well under a microsecond).

/// The byte-wise lookup table of the reflected polynomial, built at compile time.
const TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

/// The CRC-32 (IEEE) of `bytes`.
///
/// ```
/// assert_eq!(asmc_link::crc32(b"123456789"), 0xCBF4_3926);
/// assert_eq!(asmc_link::crc32(b""), 0);
/// ```
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c = TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8);
    }
    c ^ 0xFFFF_FFFF
}
