//! The cell grid of a rebuild and the slot-ordered copies of position, radius
//! and body that the candidate scan reads as contiguous memory.

/// The rows of the forward half stencil as (dy, dz), each scanning x − 1 ..= x + 1
/// (one contiguous slot range, since cells are numbered x fastest). Together with
/// the rest of the own cell and the cell at x + 1 this is the 13-cell half stencil
/// in (z, y, x) order.
pub(super) const STENCIL_ROWS: [(i64, i64); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];

/// The cell grid: `cell_start[c] .. cell_start[c + 1]` are the slots of cell c,
/// cells numbered x fastest.
pub(super) struct Grid<'a> {
    pub(super) cell_start: &'a [u32],
    pub(super) nx: usize,
    pub(super) ny: usize,
    pub(super) nz: usize,
}

impl<'a> Grid<'a> {
    pub(super) fn new(cell_start: &'a [u32], [nx, ny, nz]: [usize; 3]) -> Self {
        Grid {
            cell_start,
            nx,
            ny,
            nz,
        }
    }
}

/// Entries past the last slot in the sorted arrays (one vector group).
pub(super) const PAD: usize = 4;

/// Position, radius and body of every slot (structure of arrays, [`PAD`] extra).
#[derive(Clone, Debug, Default)]
pub(super) struct Sorted {
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) z: Vec<f64>,
    pub(super) r: Vec<f64>,
    pub(super) body: Vec<u32>,
}

impl Sorted {
    pub(super) fn view(&self) -> SortedView<'_> {
        SortedView {
            x: &self.x,
            y: &self.y,
            z: &self.z,
            r: &self.r,
            body: &self.body,
        }
    }
}

/// Read-only view of [`Sorted`].
#[derive(Clone, Copy)]
pub(super) struct SortedView<'a> {
    pub(super) x: &'a [f64],
    pub(super) y: &'a [f64],
    pub(super) z: &'a [f64],
    pub(super) r: &'a [f64],
    pub(super) body: &'a [u32],
}
