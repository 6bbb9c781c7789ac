//! Where each quantity sits in the state vector: the one place that knows the layout.
//!
//! The state is one block per moving vertebra, bottom first. A block is the vertebra's
//! generalised coordinates q (its positions, then its angles), then their rates q̇ in the
//! same order:
//!
//! | model | block (length `2 · dof`)                  | positions | angles  | height | bend angle |
//! |-------|-------------------------------------------|-----------|---------|--------|------------|
//! | 2D    | `[x, z, θ, ẋ, ż, θ̇]`                      | x, z      | θ       | z      | θ          |
//! | 3D    | `[x, y, z, T, G, P, ẋ, ẏ, ż, Ṫ, Ġ, Ṗ]`    | x, y, z   | T, G, P | z      | G          |
//!
//! Vertebrae are numbered from 0 (the bottom moving vertebra) to
//! [`StateLayout::top_vertebra`]; the fixed base has no state. Every method taking a
//! `vertebra` panics if it is not below [`StateLayout::vertebrae`].

use std::ops::Range;

use crate::params::{ModelKind, SpineParams};

/// The state layout of a spine of one model family and vertebra count. It is plain index
/// arithmetic: it neither checks nor holds a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateLayout {
    model: ModelKind,
    vertebrae: usize,
}

impl StateLayout {
    /// The layout of `vertebrae` moving vertebrae of `model` (the parameters' validation,
    /// not the layout, decides which counts are allowed: 2D one, 3D 1 to 10).
    pub const fn new(model: ModelKind, vertebrae: usize) -> Self {
        Self { model, vertebrae }
    }

    /// The layout of the spine `params` describes.
    pub const fn of(params: &SpineParams) -> Self {
        Self::new(params.model, params.vertebrae)
    }

    /// The model family.
    pub const fn model(&self) -> ModelKind {
        self.model
    }

    /// Number of moving vertebrae (= blocks).
    pub const fn vertebrae(&self) -> usize {
        self.vertebrae
    }

    /// Degrees of freedom of one moving vertebra: 3 (2D: x, z, θ) or 6 (3D: x, y, z, T, G, P).
    pub const fn dof_per_vertebra(&self) -> usize {
        match self.model {
            ModelKind::Spine2d => 3,
            ModelKind::Spine3d => 6,
        }
    }

    /// Positions (translational coordinates) of one vertebra: 2 (x, z) or 3 (x, y, z).
    pub const fn positions_per_vertebra(&self) -> usize {
        match self.model {
            ModelKind::Spine2d => 2,
            ModelKind::Spine3d => 3,
        }
    }

    /// Names of one vertebra's coordinates, in block order (ASCII, as in product.md):
    /// 2D `x, z, theta`; 3D `x, y, z, T, G, P`. A velocity is named by its coordinate.
    pub const fn coordinate_names(&self) -> &'static [&'static str] {
        match self.model {
            ModelKind::Spine2d => &["x", "z", "theta"],
            ModelKind::Spine3d => &["x", "y", "z", "T", "G", "P"],
        }
    }

    /// Length of the state vector: `2 · dof · vertebrae`.
    pub const fn state_len(&self) -> usize {
        2 * self.dof_per_vertebra() * self.vertebrae
    }

    /// The top moving vertebra (`vertebrae − 1`).
    pub const fn top_vertebra(&self) -> usize {
        self.vertebrae - 1
    }

    /// First state index of a vertebra's block.
    #[inline]
    fn block_start(&self, vertebra: usize) -> usize {
        assert!(
            vertebra < self.vertebrae,
            "vertebra {vertebra} out of range: the spine has {} moving vertebrae",
            self.vertebrae
        );
        2 * self.dof_per_vertebra() * vertebra
    }

    /// The whole block of a vertebra: coordinates, then velocities.
    pub fn block(&self, vertebra: usize) -> Range<usize> {
        let s = self.block_start(vertebra);
        s..s + 2 * self.dof_per_vertebra()
    }

    /// A vertebra's generalised coordinates q: its positions, then its angles.
    pub fn coordinates(&self, vertebra: usize) -> Range<usize> {
        let s = self.block_start(vertebra);
        s..s + self.dof_per_vertebra()
    }

    /// A vertebra's generalised velocities q̇, in the order of [`Self::coordinates`].
    pub fn velocities(&self, vertebra: usize) -> Range<usize> {
        let s = self.block_start(vertebra) + self.dof_per_vertebra();
        s..s + self.dof_per_vertebra()
    }

    /// A vertebra's positions: 2D `x, z`; 3D `x, y, z`.
    pub fn positions(&self, vertebra: usize) -> Range<usize> {
        let s = self.block_start(vertebra);
        s..s + self.positions_per_vertebra()
    }

    /// A vertebra's angles: 2D `θ`; 3D `T, G, P`.
    pub fn angles(&self, vertebra: usize) -> Range<usize> {
        let s = self.block_start(vertebra);
        s + self.positions_per_vertebra()..s + self.dof_per_vertebra()
    }

    /// The rates of a vertebra's positions: 2D `ẋ, ż`; 3D `ẋ, ẏ, ż`.
    pub fn position_rates(&self, vertebra: usize) -> Range<usize> {
        let p = self.positions(vertebra);
        p.start + self.dof_per_vertebra()..p.end + self.dof_per_vertebra()
    }

    /// The rates of a vertebra's angles: 2D `θ̇`; 3D `Ṫ, Ġ, Ṗ`.
    pub fn angle_rates(&self, vertebra: usize) -> Range<usize> {
        let a = self.angles(vertebra);
        a.start + self.dof_per_vertebra()..a.end + self.dof_per_vertebra()
    }

    /// A vertebra's x position (the horizontal axis of the bending plane x–z).
    pub fn x_position(&self, vertebra: usize) -> usize {
        self.block_start(vertebra)
    }

    /// A vertebra's height z.
    pub fn height(&self, vertebra: usize) -> usize {
        self.block_start(vertebra) + self.positions_per_vertebra() - 1
    }

    /// A vertebra's bending angle (about y, in the x–z plane): 2D θ; 3D G.
    pub fn bend_angle(&self, vertebra: usize) -> usize {
        self.block_start(vertebra)
            + match self.model {
                ModelKind::Spine2d => 2,
                ModelKind::Spine3d => 4,
            }
    }

    /// The velocity index of coordinate index `coordinate` (e.g. `rate_of(height(v))` is ż).
    /// Panics if `coordinate` is itself a velocity or beyond the state.
    pub fn rate_of(&self, coordinate: usize) -> usize {
        assert!(
            coordinate < self.state_len() && !self.is_velocity(coordinate),
            "state index {coordinate} is not a coordinate"
        );
        coordinate + self.dof_per_vertebra()
    }

    /// The rate ż of a vertebra's height.
    pub fn height_rate(&self, vertebra: usize) -> usize {
        self.height(vertebra) + self.dof_per_vertebra()
    }

    /// The rate of a vertebra's bending angle: 2D θ̇; 3D Ġ.
    pub fn bend_angle_rate(&self, vertebra: usize) -> usize {
        self.bend_angle(vertebra) + self.dof_per_vertebra()
    }

    /// The top vertebra's height z.
    pub fn top_height(&self) -> usize {
        self.height(self.top_vertebra())
    }

    /// The top vertebra's bending angle (2D θ; 3D G).
    pub fn top_bend_angle(&self) -> usize {
        self.bend_angle(self.top_vertebra())
    }

    /// The vertebra a state index belongs to. Panics if `index` is beyond the state.
    pub fn vertebra_of(&self, index: usize) -> usize {
        assert!(
            index < self.state_len(),
            "state index {index} beyond the state of length {}",
            self.state_len()
        );
        index / (2 * self.dof_per_vertebra())
    }

    /// Which of its vertebra's coordinates a state index is, or is the rate of: its position
    /// in [`Self::coordinate_names`]. Panics if `index` is beyond the state.
    pub fn coordinate_of(&self, index: usize) -> usize {
        let start = self.block_start(self.vertebra_of(index));
        (index - start) % self.dof_per_vertebra()
    }

    /// Whether a state index is an angle or an angle's rate (units rad, rad/s), not a
    /// position or its rate (m, m/s). Panics if `index` is beyond the state.
    pub fn is_angle(&self, index: usize) -> bool {
        self.coordinate_of(index) >= self.positions_per_vertebra()
    }

    /// Whether a state index is a velocity (the second half of its block).
    pub fn is_velocity(&self, index: usize) -> bool {
        !(index / self.dof_per_vertebra()).is_multiple_of(2)
    }
}
