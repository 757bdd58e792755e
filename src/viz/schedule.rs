//! The texts of a scenario's timed disturbances, logged when they start and end, on the clock
//! each event is timed on (trials or learning steps).

use crate::scenario::{Clock, Event};
use std::collections::BTreeMap;

/// The texts of a scenario's timed disturbances, by the clock and the value at which they start
/// or end.
pub(super) fn schedule(events: &[Event]) -> BTreeMap<(Clock, usize), Vec<String>> {
    let mut s: BTreeMap<(Clock, usize), Vec<String>> = BTreeMap::new();
    for ev in events {
        // Segment changes are logged when the experiment applies them (on_event).
        let when = ev.when();
        let mut put = |at: usize, text: String| s.entry((when.clock, at)).or_default().push(text);
        let to = when.to.unwrap_or(when.from);
        let by = when.describe(to);
        match ev {
            Event::Segment { .. } => {}
            Event::CameraDrift {
                camera,
                rotation_deg,
                translation_mm,
                focal_scale,
                ..
            } => {
                put(
                    when.from,
                    format!(
                        "camera {camera} drift starts: to rotation {rotation_deg:?} deg, translation {translation_mm:?} mm, focal x{focal_scale} by {by}"
                    ),
                );
                if to > when.from {
                    put(to, format!("camera {camera} drift complete (it stays)"));
                }
            }
            Event::EncoderDrift {
                joint, offset_deg, ..
            } => {
                put(
                    when.from,
                    format!("encoder {joint} drift starts: to {offset_deg:+} deg by {by}"),
                );
                if to > when.from {
                    put(to, format!("encoder {joint} drift complete (it stays)"));
                }
            }
            Event::Noise { sigma, .. } => {
                put(when.from, format!("sensor noise sigma {sigma} starts"));
                if let Some(to) = when.to {
                    put(to + 1, format!("sensor noise sigma {sigma} ends"));
                }
            }
            Event::Reflex {
                camera,
                pixel,
                intensity,
                ..
            } => {
                put(
                    when.from,
                    format!("reflex on camera {camera} at {pixel:?} ({intensity}) starts"),
                );
                if let Some(to) = when.to {
                    put(
                        to + 1,
                        format!("reflex on camera {camera} at {pixel:?} ends"),
                    );
                }
            }
            Event::Dimming { factor, .. } => {
                put(when.from, format!("lamp dimming x{factor} starts"));
                if let Some(to) = when.to {
                    put(to + 1, format!("lamp dimming x{factor} ends"));
                }
            }
        }
    }
    s
}
