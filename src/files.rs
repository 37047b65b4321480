//! Reading a local file whole, with a size limit: the one way the model,
//! clip, mesh and features loaders read their input.
//!
//! The limit is enforced while reading (at most `limit + 1` bytes are read),
//! not only from the file's metadata, so a file that grows after it was
//! measured, or a pipe or device that has no size, cannot make the reader
//! allocate more than the limit. Callers turn [`LimitedReadError`] into
//! their own typed errors. This module does not parse anything.

use std::io::Read;
use std::path::Path;

/// Why [`read_limited`] gave no bytes.
#[derive(Debug, thiserror::Error)]
pub enum LimitedReadError {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The file holds more than the limit.
    #[error("larger than {limit} bytes")]
    TooLarge { limit: u64 },
}

/// The whole of `path` if it holds at most `limit` bytes.
pub fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>, LimitedReadError> {
    let file = std::fs::File::open(path)?;
    let hint = file.metadata().map(|m| m.len()).unwrap_or(0).min(limit);
    let mut bytes = Vec::with_capacity(hint as usize);
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(LimitedReadError::TooLarge { limit });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_up_to_the_limit_and_refuses_one_byte_more() {
        let dir = std::env::temp_dir().join(format!("mimic-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("ten.bin");
        std::fs::write(&path, [7u8; 10]).unwrap();
        assert_eq!(read_limited(&path, 10).unwrap(), vec![7u8; 10]);
        assert!(matches!(
            read_limited(&path, 9),
            Err(LimitedReadError::TooLarge { limit: 9 })
        ));
        let missing = read_limited(&dir.join("missing"), 10);
        assert!(matches!(missing, Err(LimitedReadError::Io(_))));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
