//! The message types of wvbi's own logs: `ros2msg` schemas under `schemas/wvbi_msgs/msg/`, each
//! embedded into every log that uses it, with `cdr` (little-endian) message encoding.
//!
//! Every wvbi message is a flat struct of `float64` fields, each either a scalar or a sequence
//! with one entry per labelled entry of the channel (`float64[]`). A message's values are passed
//! to and from the writer and reader as one flat `&[f64]` laid out field by field in schema order:
//! for [`MessageType::VerticalLateral`] with n labels, `vertical[0..n]` then `lateral[0..n]`.

/// The schema version of the logs this wvbi writes: bumped when a message type, a reserved
/// channel, a metadata key or the layout of the chunks changes, or when the simulator's numbers
/// change by design (every log's bytes). Written into every log (`wvbi.run` metadata and channel
/// metadata); `schemas/README.md` lists the versions and what changed.
///
/// - 1: the first version.
/// - 2: chunks in time order across every channel (version 1's simulator wrote one channel
///   after the other), zstd level 1 instead of 3, and the modal solver's sidewalk decimated in
///   modal coordinates before its rows are applied (the same values up to rounding).
///
/// Every version from 1 to this one is read the same way: the messages did not change.
pub const LOG_SCHEMA_VERSION: u32 = 2;

/// Whether this wvbi reads a log of schema version `text` (the `log_schema_version` of its
/// `wvbi.run` record, or a channel's `wvbi.schema_version`): `Err` with what is wrong when it
/// is not a version from 1 to [`LOG_SCHEMA_VERSION`].
pub fn check_log_schema_version(text: &str) -> Result<u32, String> {
    match text.trim().parse::<u32>() {
        Ok(v) if (1..=LOG_SCHEMA_VERSION).contains(&v) => Ok(v),
        Ok(v) if v > LOG_SCHEMA_VERSION => Err(format!(
            "log schema version {v} is newer than this wvbi {} reads (versions 1 to \
             {LOG_SCHEMA_VERSION}): read it with the wvbi that wrote it, or a later one",
            crate::PROGRAM_VERSION
        )),
        _ => Err(format!(
            "log schema version `{text}` is not a version this wvbi reads (a whole number from 1 \
             to {LOG_SCHEMA_VERSION})"
        )),
    }
}

/// The schema encoding of every wvbi message type.
pub const SCHEMA_ENCODING: &str = "ros2msg";

/// The message encoding of every wvbi channel.
pub const MESSAGE_ENCODING: &str = "cdr";

/// One field of a wvbi message type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// The field name in the schema (and in Foxglove's plot paths: `/vehicle/seat/acceleration.vertical`).
    pub name: &'static str,
    /// `float64` (one value) or `float64[]` (one value per labelled entry).
    pub per_entry: bool,
}

const fn scalar(name: &'static str) -> Field {
    Field {
        name,
        per_entry: false,
    }
}

const fn per_entry(name: &'static str) -> Field {
    Field {
        name,
        per_entry: true,
    }
}

/// The message types of wvbi logs (one `schemas/wvbi_msgs/msg/*.msg` file each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MessageType {
    /// `float64[] vertical`, `float64[] lateral`: sidewalk points, control points, wheels.
    VerticalLateral,
    /// `float64 vertical`, `float64 lateral`: one point (the driver's seat).
    VerticalLateralPoint,
    /// `float64[] displacement`, `float64[] velocity`, `float64[] acceleration` per vehicle DOF.
    BodyState,
    /// `float64 x`: position along the deck.
    VehiclePosition,
    /// `float64 speed`, `float64 yaw_angle`: wind relative to the vehicle.
    RelativeWind,
    /// `float64[] values`: one value per labelled entry (wind field points).
    FieldValues,
}

impl MessageType {
    /// Every message type, in a fixed order.
    pub const ALL: [MessageType; 6] = [
        MessageType::VerticalLateral,
        MessageType::VerticalLateralPoint,
        MessageType::BodyState,
        MessageType::VehiclePosition,
        MessageType::RelativeWind,
        MessageType::FieldValues,
    ];

    /// The schema name written into the log (`wvbi_msgs/msg/VerticalLateral`).
    pub fn schema_name(self) -> &'static str {
        match self {
            MessageType::VerticalLateral => "wvbi_msgs/msg/VerticalLateral",
            MessageType::VerticalLateralPoint => "wvbi_msgs/msg/VerticalLateralPoint",
            MessageType::BodyState => "wvbi_msgs/msg/BodyState",
            MessageType::VehiclePosition => "wvbi_msgs/msg/VehiclePosition",
            MessageType::RelativeWind => "wvbi_msgs/msg/RelativeWind",
            MessageType::FieldValues => "wvbi_msgs/msg/FieldValues",
        }
    }

    /// The schema text (the `.msg` file, embedded at build time).
    pub fn schema_text(self) -> &'static str {
        match self {
            MessageType::VerticalLateral => {
                include_str!("../../schemas/wvbi_msgs/msg/VerticalLateral.msg")
            }
            MessageType::VerticalLateralPoint => {
                include_str!("../../schemas/wvbi_msgs/msg/VerticalLateralPoint.msg")
            }
            MessageType::BodyState => include_str!("../../schemas/wvbi_msgs/msg/BodyState.msg"),
            MessageType::VehiclePosition => {
                include_str!("../../schemas/wvbi_msgs/msg/VehiclePosition.msg")
            }
            MessageType::RelativeWind => {
                include_str!("../../schemas/wvbi_msgs/msg/RelativeWind.msg")
            }
            MessageType::FieldValues => include_str!("../../schemas/wvbi_msgs/msg/FieldValues.msg"),
        }
    }

    /// The fields, in schema order.
    pub fn fields(self) -> &'static [Field] {
        const VL: [Field; 2] = [per_entry("vertical"), per_entry("lateral")];
        const VLP: [Field; 2] = [scalar("vertical"), scalar("lateral")];
        const BODY: [Field; 3] = [
            per_entry("displacement"),
            per_entry("velocity"),
            per_entry("acceleration"),
        ];
        const POS: [Field; 1] = [scalar("x")];
        const WIND: [Field; 2] = [scalar("speed"), scalar("yaw_angle")];
        const FIELD: [Field; 1] = [per_entry("values")];
        match self {
            MessageType::VerticalLateral => &VL,
            MessageType::VerticalLateralPoint => &VLP,
            MessageType::BodyState => &BODY,
            MessageType::VehiclePosition => &POS,
            MessageType::RelativeWind => &WIND,
            MessageType::FieldValues => &FIELD,
        }
    }

    /// Whether the type has per-entry (array) fields, and so needs labels.
    pub fn has_entries(self) -> bool {
        self.fields().iter().any(|f| f.per_entry)
    }

    /// The number of f64 values of one message with `entries` labelled entries.
    pub fn width(self, entries: usize) -> usize {
        self.fields()
            .iter()
            .map(|f| if f.per_entry { entries } else { 1 })
            .sum()
    }

    /// The type with this schema name, if it is one of wvbi's.
    pub fn from_schema_name(name: &str) -> Option<MessageType> {
        MessageType::ALL
            .into_iter()
            .find(|t| t.schema_name() == name)
    }
}
