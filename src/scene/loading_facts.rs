//! What the scene tells its loading: the facts of the rest of the scene and the derived
//! figures, in the loading module's own types (a loading reads no scene type).

use super::{Body, Derived, Scene};
use crate::loading::{Figures, RectFacts, SceneFacts};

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
