//! PNG output, written atomically (temporary file in the same directory, then rename), as
//! SPEC §6 asks of every output: a failed run never leaves a truncated file.

use crate::RenderError;
use image::{ImageFormat, RgbImage};
use std::path::Path;

/// Write `img` as PNG to `path` (temporary file + rename).
pub fn save_png(img: &RgbImage, path: &Path) -> Result<(), RenderError> {
    let err =
        |e: &dyn std::fmt::Display| RenderError::Write { path: path.to_path_buf(), message: e.to_string() };
    let name = path.file_name().ok_or_else(|| err(&"not a file path"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = img
        .save_with_format(&tmp, ImageFormat::Png)
        .map_err(|e| err(&e))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| err(&e)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
