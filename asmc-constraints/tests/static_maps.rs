//! `ConstraintMap::is_static`, which lets the controller skip `partial_t x`: the maps that say
//! they are static (the logistic box, the identity) have a zero time derivative at every `zeta`
//! and `t`; a map that moves (the funnels) does not say so.

use asmc_constraints::{ChannelFunnel, FunnelMap, IdentityMap, LogisticBox};
use asmc_core::ConstraintMap;
use nalgebra::Vector2;
use proptest::prelude::*;

proptest! {
    #[test]
    fn static_maps_have_a_zero_time_derivative(
        lo in prop::array::uniform2(-5f64..-1e-3),
        hi in prop::array::uniform2(1e-3f64..5.0),
        zeta in prop::array::uniform2(-700f64..700.0),
        t in -1e6f64..1e6,
    ) {
        let bx = LogisticBox::new(Vector2::from(lo), Vector2::from(hi)).unwrap();
        let zeta = Vector2::from(zeta);
        prop_assert!(ConstraintMap::<f64, 2>::is_static(&bx));
        prop_assert_eq!(bx.time_derivative(&zeta, t), Vector2::zeros());
        prop_assert!(ConstraintMap::<f64, 2>::is_static(&IdentityMap));
        prop_assert_eq!(ConstraintMap::<f64, 2>::time_derivative(&IdentityMap, &zeta, t), Vector2::zeros());
        // Through a reference, as the controller may hold a map.
        prop_assert!(ConstraintMap::<f64, 2>::is_static(&&bx));
    }
}

/// The funnel shrinks: its time derivative is not zero, and it does not claim to be static.
#[test]
fn a_moving_map_is_not_static() {
    let f = FunnelMap::<f64, 2>::symmetric(1.0, 0.1, 0.2).unwrap();
    assert!(!f.is_static());
    assert_ne!(
        f.time_derivative(&Vector2::new(0.3, -0.2), 1.0),
        Vector2::zeros()
    );
}

/// The per-channel funnel moves too (a constant wall in one channel, `gamma = 0`, does not make
/// the map static): it does not claim to be static.
#[test]
fn a_per_channel_funnel_is_not_static() {
    let f = ChannelFunnel::log_barrier(
        Vector2::new(1.0, 2.0),
        Vector2::new(0.1, 2.0),
        Vector2::new(0.5, 0.0),
    )
    .unwrap();
    assert!(!ConstraintMap::<f64, 2>::is_static(&f));
    let rate = f.time_derivative(&Vector2::new(0.3, -0.2), 1.0);
    assert_ne!(rate[0], 0.0);
}
