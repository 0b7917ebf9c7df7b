//! Time-varying prescribed-performance funnels. (Filled by the Table 1 issue.)
