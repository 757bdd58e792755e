//! The texts of a scenario's timed disturbances, logged at the trials they start and end at.

use crate::scenario::Event;
use std::collections::BTreeMap;

/// The texts of a scenario's timed disturbances, by the trial they start or end at.
pub(super) fn schedule(events: &[Event]) -> BTreeMap<usize, Vec<String>> {
    let mut s: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    let mut put = |t: usize, text: String| s.entry(t).or_default().push(text);
    for ev in events {
        match ev {
            // Logged when the experiment applies it (on_event).
            Event::Segment { .. } => {}
            Event::CameraDrift { .. } | Event::EncoderDrift { .. } => drift(ev, &mut put),
            Event::Noise { .. } | Event::Reflex { .. } | Event::Dimming { .. } => {
                window(ev, &mut put)
            }
        }
    }
    s
}

/// The start and the end of a drift (camera or encoder): it ramps up and stays.
fn drift(ev: &Event, put: &mut impl FnMut(usize, String)) {
    match ev {
        Event::CameraDrift {
            camera,
            from_trial,
            to_trial,
            rotation_deg,
            translation_mm,
            focal_scale,
        } => {
            put(
                *from_trial,
                format!(
                    "camera {camera} drift starts: to rotation {rotation_deg:?} deg, translation {translation_mm:?} mm, focal x{focal_scale} by trial {to_trial}"
                ),
            );
            if to_trial > from_trial {
                put(
                    *to_trial,
                    format!("camera {camera} drift complete (it stays)"),
                );
            }
        }
        Event::EncoderDrift {
            joint,
            from_trial,
            to_trial,
            offset_deg,
        } => {
            put(
                *from_trial,
                format!("encoder {joint} drift starts: to {offset_deg:+} deg by trial {to_trial}"),
            );
            if to_trial > from_trial {
                put(
                    *to_trial,
                    format!("encoder {joint} drift complete (it stays)"),
                );
            }
        }
        _ => {}
    }
}

/// The start and, if it has one, the end of a disturbance in force over a window of trials
/// (noise, a reflex, dimming).
fn window(ev: &Event, put: &mut impl FnMut(usize, String)) {
    match ev {
        Event::Noise {
            from_trial,
            to_trial,
            sigma,
        } => {
            put(*from_trial, format!("sensor noise sigma {sigma} starts"));
            if let Some(to) = to_trial {
                put(to + 1, format!("sensor noise sigma {sigma} ends"));
            }
        }
        Event::Reflex {
            camera,
            from_trial,
            to_trial,
            pixel,
            intensity,
        } => {
            put(
                *from_trial,
                format!("reflex on camera {camera} at {pixel:?} ({intensity}) starts"),
            );
            if let Some(to) = to_trial {
                put(
                    to + 1,
                    format!("reflex on camera {camera} at {pixel:?} ends"),
                );
            }
        }
        Event::Dimming {
            from_trial,
            to_trial,
            factor,
        } => {
            put(*from_trial, format!("lamp dimming x{factor} starts"));
            if let Some(to) = to_trial {
                put(to + 1, format!("lamp dimming x{factor} ends"));
            }
        }
        _ => {}
    }
}
