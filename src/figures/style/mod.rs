//! The look shared by every figure: the embedded font, sizes that stay legible at
//! print size, palettes, tick formats, titles with sub- and superscripts, and the
//! one place that turns a drawing into a PNG and an SVG file.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

mod axes;
mod legend;
mod lines;
mod numbers;
mod raster_segments;
mod render;
mod rich_text;
mod svg_paths;
mod theme;

pub(crate) use axes::*;
pub(crate) use numbers::*;
pub(crate) use rich_text::*;
pub(crate) use theme::*;
// (named: plotters's prelude has a DrawResult of its own)
pub(crate) use axes::DrawResult;
pub(crate) use legend::*;
pub(crate) use lines::*;
pub(crate) use raster_segments::*;
pub(crate) use render::*;
pub(crate) use svg_paths::*;
