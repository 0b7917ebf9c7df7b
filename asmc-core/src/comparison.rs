//! Reconstructions of the comparison designs [1] (PPC) and [31] (adaptive PI). (Filled by the Table 1 issue.)
