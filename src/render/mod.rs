//! Pictures of packings, like the paper's Figs. 5–13: the box, the H line, the disks and,
//! optionally, their contacts.

mod forces_svg;
mod key;
mod packing_png;
mod packing_svg;

pub use forces_svg::forces_svg;
pub(crate) use forces_svg::LEGEND_PX as FORCES_LEGEND_PX;
pub use key::{diameters_present, scale_bar_mm};
pub use packing_png::{packing_png, PNG_MAX_SIDE};
pub use packing_svg::{
    fill_for, legend_panel, packing_panel, packing_panel_frame, packing_svg, panels_svg,
    radius_range, LegendItem, Panel, RenderOptions, LID_LEGEND, LID_RING,
};

/// `1 particle`, `39 particles`: the count in a picture's caption.
pub fn particle_count(n: usize) -> String {
    format!("{n} particle{}", if n == 1 { "" } else { "s" })
}
