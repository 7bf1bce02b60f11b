//! The study's experimental factors — object shapes, object sizes and hand orientations — and
//! the machinery every closed list of names in graspx shares.
//!
//! These enums are the single source of truth for the names a manifest, a record or a plot may
//! use. Each is declared with [`named_enum!`], which gives it `ALL` (every value in the canonical
//! order), `NAMES`, `name()`, `Display`, `FromStr` and serde/schemars support, so a name is
//! spelled in exactly one place. An unknown name is rejected with [`UnknownName`], which lists
//! the allowed names and, when one is close, suggests it ("did you mean").

pub mod features;
pub mod hand;
pub mod registry;

use std::fmt;

/// Declares a closed list of user-facing names as a `Copy` enum.
///
/// Generates `ALL`, `NAMES`, `KIND`, `name()`, `Display`, `FromStr` (error: [`UnknownName`]),
/// `Serialize`, `JsonSchema` (variant doc comments become schema descriptions) and a
/// `Deserialize` whose error names the kind of thing ("unknown shape `cylindr`, …") so manifest
/// diagnostics can say what was expected. The declaration order is the canonical order: `Ord`
/// follows it and lists in a manifest are sorted by it.
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        pub enum $ty:ident ($kind:literal) {
            $( $(#[$variant_meta:meta])* $variant:ident = $name:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(
            Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord,
            ::serde::Serialize, ::schemars::JsonSchema,
        )]
        pub enum $ty {
            $( $(#[$variant_meta])* #[serde(rename = $name)] $variant ),+
        }

        impl $ty {
            /// Every value, in the canonical order.
            pub const ALL: [$ty; [$($name),+].len()] = [$($ty::$variant),+];
            /// The user-facing names, in the same order as `ALL`.
            pub const NAMES: [&'static str; [$($name),+].len()] = [$($name),+];
            /// What one value is called in messages.
            pub const KIND: &'static str = $kind;

            /// The user-facing name (as written in manifests and records).
            pub const fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $ty {
            type Err = $crate::vocabulary::UnknownName;

            fn from_str(text: &str) -> Result<Self, Self::Err> {
                Self::ALL
                    .into_iter()
                    .find(|value| value.name() == text)
                    .ok_or_else(|| $crate::vocabulary::UnknownName::new(Self::KIND, text, &Self::NAMES))
            }
        }

        impl<'de> ::serde::Deserialize<'de> for $ty {
            fn deserialize<D: ::serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                struct NameVisitor;

                impl ::serde::de::Visitor<'_> for NameVisitor {
                    type Value = $ty;

                    fn expecting(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                        write!(f, "one of the {} names", $kind)
                    }

                    fn visit_str<E: ::serde::de::Error>(self, text: &str) -> Result<$ty, E> {
                        text.parse()
                            .map_err(|unknown: $crate::vocabulary::UnknownName| E::custom(unknown.serde_message()))
                    }
                }

                deserializer.deserialize_str(NameVisitor)
            }
        }
    };
}

pub(crate) use named_enum;

/// A name that is not in a closed list, with the list and the closest match.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct UnknownName {
    /// What kind of name was expected, e.g. "shape".
    pub kind: &'static str,
    /// The name that was given.
    pub found: String,
    /// Every allowed name, in canonical order.
    pub allowed: &'static [&'static str],
    /// The allowed name closest to `found`, if any is close enough to be a likely typo.
    pub suggestion: Option<&'static str>,
}

impl UnknownName {
    pub fn new(kind: &'static str, found: &str, allowed: &'static [&'static str]) -> Self {
        Self {
            kind,
            found: found.to_owned(),
            allowed,
            suggestion: did_you_mean(found, allowed.iter().copied()),
        }
    }

    /// The message in serde's own "unknown variant" dialect, which the manifest diagnostics
    /// parse back into found / allowed / did-you-mean.
    pub fn serde_message(&self) -> String {
        let allowed: Vec<String> = self
            .allowed
            .iter()
            .map(|name| format!("`{name}`"))
            .collect();
        format!(
            "unknown {} `{}`, expected one of {}",
            self.kind,
            self.found,
            allowed.join(", ")
        )
    }
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} \"{}\" (allowed: {})",
            self.kind,
            self.found,
            self.allowed.join(", ")
        )?;
        if let Some(suggestion) = self.suggestion {
            write!(f, "; did you mean \"{suggestion}\"?")?;
        }
        Ok(())
    }
}

use crate::suggest::did_you_mean;

named_enum! {
    /// An object shape of the study (each comes in three sizes, see [`Size`]).
    pub enum Shape ("shape") {
        /// A rectangular box.
        Box = "box",
        /// An upright circular cylinder.
        Cylinder = "cylinder",
        /// An open bowl with a rectangular footprint.
        RectangularBowl = "rectangular_bowl",
        /// An open bowl with a round footprint.
        RoundedBowl = "rounded_bowl",
        /// A tall bottle with a narrow neck.
        TallBottle = "tall_bottle",
        /// A short bottle with a narrow neck.
        ShortBottle = "short_bottle",
        /// A vase: wide body narrowing toward the top.
        Vase = "vase",
        /// An hourglass: wide at both ends, narrow waist.
        Hourglass = "hourglass",
    }
}

impl Shape {
    /// The two open bowls, which the reference gives a longer first phase.
    pub const fn is_bowl(self) -> bool {
        matches!(self, Shape::RectangularBowl | Shape::RoundedBowl)
    }
}

named_enum! {
    /// An object size: every shape's nominal (large) dimensions are multiplied by [`Size::scale`].
    pub enum Size ("size") {
        /// Nominal dimensions (scale 1.0).
        Large = "large",
        /// Dimensions scaled by 0.85.
        Medium = "medium",
        /// Dimensions scaled by 0.70.
        Small = "small",
    }
}

impl Size {
    /// The factor applied to a shape's nominal dimensions.
    pub const fn scale(self) -> f64 {
        match self {
            Size::Large => 1.0,
            Size::Medium => 0.85,
            Size::Small => 0.70,
        }
    }
}

named_enum! {
    /// How the hand approaches the object.
    pub enum Orientation ("orientation") {
        /// Side approach: the palm faces the object horizontally.
        Normal = "normal",
        /// Top-down approach: the palm faces down onto the object.
        TopDown = "top_down",
        /// Side approach with the hand rolled 90° about the approach axis.
        Rotated = "rotated",
    }
}

named_enum! {
    /// How a grasp attempt ended: the object reached the success height, or it did not.
    pub enum GraspOutcome ("grasp outcome") {
        /// The object reached the success height.
        Success = "success",
        /// The object stayed below it.
        Failure = "failure",
    }
}

impl GraspOutcome {
    pub const fn of(success: bool) -> Self {
        if success {
            GraspOutcome::Success
        } else {
            GraspOutcome::Failure
        }
    }
}

/// One cell of the experimental design: a shape at a size, approached from an orientation.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub struct Configuration {
    pub shape: Shape,
    pub size: Size,
    pub orientation: Orientation,
}

impl fmt::Display for Configuration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}/{}", self.shape, self.size, self.orientation)
    }
}
