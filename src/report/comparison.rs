//! `comparison.csv`: one row per channel, the columns of
//! [`ChannelComparison`] in order.

use crate::compare::ChannelComparison;

/// The comparison as CSV text (floats at round-trip precision).
pub fn to_csv(rows: &[ChannelComparison]) -> Result<String, std::io::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row).map_err(std::io::Error::other)?;
    }
    let bytes = writer.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8(bytes).expect("CSV of ASCII names and numbers is UTF-8"))
}
