//! TEMPORARY lead copy; replaced by the manifest helper's vocabulary.
use serde::{Deserialize, Serialize};
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape { Box, Cylinder, RectangularBowl, RoundedBowl, TallBottle, ShortBottle, Vase, Hourglass }
impl Shape {
    pub const ALL: [Shape; 8] = [Shape::Box, Shape::Cylinder, Shape::RectangularBowl, Shape::RoundedBowl, Shape::TallBottle, Shape::ShortBottle, Shape::Vase, Shape::Hourglass];
    pub fn name(self) -> &'static str { match self { Shape::Box => "box", Shape::Cylinder => "cylinder", Shape::RectangularBowl => "rectangular_bowl", Shape::RoundedBowl => "rounded_bowl", Shape::TallBottle => "tall_bottle", Shape::ShortBottle => "short_bottle", Shape::Vase => "vase", Shape::Hourglass => "hourglass" } }
}
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Size { Large, Medium, Small }
impl Size {
    pub const ALL: [Size; 3] = [Size::Large, Size::Medium, Size::Small];
    pub fn scale(self) -> f64 { match self { Size::Large => 1.0, Size::Medium => 0.85, Size::Small => 0.7 } }
    pub fn name(self) -> &'static str { match self { Size::Large => "large", Size::Medium => "medium", Size::Small => "small" } }
}
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation { Normal, TopDown, Rotated }
impl Orientation {
    pub const ALL: [Orientation; 3] = [Orientation::Normal, Orientation::TopDown, Orientation::Rotated];
    pub fn name(self) -> &'static str { match self { Orientation::Normal => "normal", Orientation::TopDown => "top_down", Orientation::Rotated => "rotated" } }
}
