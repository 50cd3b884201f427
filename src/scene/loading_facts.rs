//! What the scene tells its loading: the facts of the rest of the scene and the derived
//! figures, in the loading module's own types (a loading reads no scene type).

use super::{Body, Defects, Derived, Scene};
use crate::loading::{DurationEstimate, Figures, RectFacts, SceneFacts};

impl Scene {
    /// The facts of this scene that its loading's checks and figures read.
    pub fn loading_facts(&self) -> SceneFacts {
        SceneFacts {
            size: self.body.size(),
            rect: match self.body {
                Body::Rect {
                    width,
                    height,
                    spacing,
                    ..
                } => Some(RectFacts {
                    width,
                    height,
                    spacing,
                }),
                Body::Disk { .. } => None,
            },
            youngs_modulus: self.material.youngs_modulus,
            contact_stiffness: self.contact.stiffness,
            damping_ratio: self.damping.ratio,
            force_drop: self.stop.force_below_peak_fraction,
            max_travel: self.stop.max_travel,
            max_steps: self.stop.max_steps,
            density: self.material.density,
            defective: match &self.defects {
                Defects::None => false,
                Defects::List(list) => !list.is_empty(),
                Defects::Random {
                    d_over_d0,
                    count_at_d0,
                    ..
                } => count_at_d0 * d_over_d0 * d_over_d0 > 0.0,
            },
        }
    }
}

impl Derived {
    /// The figures of `scene` (which these quantities were derived from) that its loading reads.
    pub fn figures(&self, scene: &Scene) -> Figures {
        Figures {
            facts: scene.loading_facts(),
            spacing: self.spacing,
            dt: self.dt,
            transit_time: self.transit_time,
            critical_stretch: self.critical_stretch,
            splitting_load: self.splitting_load,
        }
    }
}

/// The length of `scene`'s test, estimated by its loading
/// ([`crate::loading::LoadingSpec::duration`]) from the
/// figures `d` derived from it; `None` for a loading without a model.
pub fn estimate_duration(scene: &Scene, d: &Derived) -> Option<DurationEstimate> {
    scene.loading.spec().duration(&d.figures(scene))
}
