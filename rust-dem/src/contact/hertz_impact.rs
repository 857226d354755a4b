//! One Hertz collision followed in time on its own: from a state part-way in (overlap and
//! approach rate), where it began, how deep it will go and how long it lasts, and the Young's
//! modulus that would keep its largest overlap at a given value.
//!
//! The normal law is the solver's own ([`HertzLanes`] at one lane: elastic
//! 4/3 E* sqrt(R*) delta^(3/2) plus the restitution dashpot), integrated with fourth-order
//! Runge-Kutta in 2,000 steps per collision, forwards to the turning point and backwards to the
//! first touch. The damped Hertz law is self-similar (Tsuji et al. 1992: e does not depend on
//! the speed), so at a fixed approach speed the largest overlap scales as E*^(-2/5).
//! Used to tell a contact that is too soft for its speed from a time step that does not
//! resolve it, when a run stops on too large an overlap.

use super::normal_hertz::HertzLanes;

/// t_c sqrt[5](R* E*^2 v / m*^2) of the elastic Hertz impact (Johnson, Contact Mechanics,
/// 1985, section 11.4).
const DURATION_FACTOR: f64 = 2.868;
/// Integration steps per elastic collision time.
const STEPS_PER_COLLISION: f64 = 2000.0;

/// A Hertz contact with restitution damping: the pair's effective values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzImpact {
    /// Effective Young's modulus E*, Pa.
    pub effective_youngs_modulus: f64,
    /// Effective radius R*, m.
    pub effective_radius: f64,
    /// Effective mass m*, kg.
    pub effective_mass: f64,
    /// Damping factor beta (<= 0; 0 is elastic), as in the pair table.
    pub damping_factor: f64,
}

/// What [`HertzImpact::follow`] finds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// Approach speed at first touch, m/s.
    pub approach_speed: f64,
    /// Largest overlap, m.
    pub max_overlap: f64,
    /// Time from first touch to the largest overlap, s.
    pub compression_time: f64,
}

impl HertzImpact {
    /// Largest overlap (m) of an elastic impact at approach speed `speed` (m/s), closed form.
    pub fn elastic_max_overlap(&self, speed: f64) -> f64 {
        (15.0 * self.effective_mass * speed * speed
            / (16.0 * self.effective_youngs_modulus * self.effective_radius.sqrt()))
        .powf(0.4)
    }

    /// Duration (s) of an elastic impact at approach speed `speed` (m/s), closed form.
    pub fn elastic_duration(&self, speed: f64) -> f64 {
        DURATION_FACTOR
            * (self.effective_mass * self.effective_mass
                / (self.effective_radius
                    * self.effective_youngs_modulus
                    * self.effective_youngs_modulus
                    * speed))
                .powf(0.2)
    }

    /// Twice the elastic energy stored at overlap `overlap` (m) per effective mass, m2/s2: what
    /// the square of the approach rate loses on the way in to that overlap.
    fn stored_speed_squared(&self, overlap: f64) -> f64 {
        16.0 / 15.0
            * self.effective_youngs_modulus
            * self.effective_radius.sqrt()
            * overlap.max(0.0).powf(2.5)
            / self.effective_mass
    }

    /// d(overlap)/dt and d(approach rate)/dt at overlap `overlap` (m) and approach rate `rate`
    /// (m/s): the repulsion decelerates the approach.
    fn rates(&self, overlap: f64, rate: f64) -> (f64, f64) {
        let law = HertzLanes::<f64>::new(
            self.effective_youngs_modulus,
            self.damping_factor,
            overlap.max(0.0),
            self.effective_radius,
            self.effective_mass,
        );
        let force = law.elastic + law.damping_coefficient * rate;
        (rate, -force / self.effective_mass)
    }

    fn runge_kutta(&self, state: (f64, f64), h: f64) -> (f64, f64) {
        let (x, v) = state;
        let k1 = self.rates(x, v);
        let k2 = self.rates(x + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
        let k3 = self.rates(x + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
        let k4 = self.rates(x + h * k3.0, v + h * k3.1);
        (
            x + h / 6.0 * (k1.0 + 2.0 * (k2.0 + k3.0) + k4.0),
            v + h / 6.0 * (k1.1 + 2.0 * (k2.1 + k3.1) + k4.1),
        )
    }

    /// Follows the collision that is at overlap `overlap` (m) with approach rate `rate` (m/s,
    /// > 0 approaching): backwards to the first touch, forwards to the turning point.
    pub fn follow(&self, overlap: f64, rate: f64) -> Collision {
        let guess = (rate * rate + self.stored_speed_squared(overlap)).sqrt();
        let h = self.elastic_duration(guess.max(f64::MIN_POSITIVE)) / STEPS_PER_COLLISION;
        let limit = 10 * STEPS_PER_COLLISION as usize;
        // Backwards: the last state with a positive overlap and the fraction of a step to zero.
        // A collision already rebounding (rate <= 0) passed its deepest point on the way.
        let (mut state, mut before, mut deepest) = ((overlap, rate), 0.0, overlap.max(0.0));
        for _ in 0..limit {
            if state.0 <= 0.0 {
                break;
            }
            let next = self.runge_kutta(state, -h);
            deepest = deepest.max(next.0);
            if next.0 <= 0.0 {
                let fraction = state.0 / (state.0 - next.0);
                before += fraction * h;
                state = (0.0, state.1 + fraction * (next.1 - state.1));
                break;
            }
            state = next;
            before += h;
        }
        let approach_speed = state.1;
        // Forwards from the given state to where the approach rate changes sign.
        let (mut state, mut after) = ((overlap.max(0.0), rate), 0.0);
        for _ in 0..limit {
            if state.1 <= 0.0 {
                break;
            }
            let next = self.runge_kutta(state, h);
            if next.1 <= 0.0 {
                let fraction = state.1 / (state.1 - next.1);
                after += fraction * h;
                // Near the turning point the overlap is flat in time: the step's end is exact
                // to the integration order.
                state = (state.0.max(next.0), 0.0);
                break;
            }
            state = next;
            after += h;
        }
        Collision {
            approach_speed,
            max_overlap: state.0.max(deepest),
            compression_time: before + after,
        }
    }

    /// The factor by which E* must grow for a collision whose largest overlap is `reached` (m)
    /// at the same approach speed to stop at `overlap` (m): the overlap scales as E*^(-2/5).
    pub fn stiffening_for(reached: f64, overlap: f64) -> f64 {
        (reached / overlap).powf(2.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::damping_factor_from_restitution;

    /// A 2.7 mm glass bead (2,500 kg/m3, E = 5e6 Pa, nu = 0.45) against another.
    fn beads(restitution: f64) -> HertzImpact {
        let radius: f64 = 1.35e-3;
        let mass = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        HertzImpact {
            effective_youngs_modulus: 5e6 / (2.0 * (1.0 - 0.45 * 0.45)),
            effective_radius: radius / 2.0,
            effective_mass: mass / 2.0,
            damping_factor: damping_factor_from_restitution(restitution),
        }
    }

    #[test]
    fn elastic_collision_matches_hertz_closed_form() {
        // Reference: Hertz's closed forms (Johnson 1985): largest overlap, and the compression
        // lasting half the collision time.
        let impact = beads(1.0);
        for speed in [0.1, 2.0, 60.0] {
            let collision = impact.follow(0.0, speed);
            let largest = impact.elastic_max_overlap(speed);
            let half = 0.5 * impact.elastic_duration(speed);
            assert!((collision.max_overlap - largest).abs() < 1e-6 * largest);
            // 2.868 is the published factor to four figures (2.8683).
            assert!((collision.compression_time - half).abs() < 2e-4 * half);
            // Half-way in, backwards finds the approach speed again.
            let rate = (speed * speed - impact.stored_speed_squared(0.5 * largest)).sqrt();
            let midway = impact.follow(0.5 * largest, rate);
            assert!((midway.approach_speed - speed).abs() < 1e-6 * speed);
            assert!((midway.max_overlap - largest).abs() < 1e-6 * largest);
        }
    }

    #[test]
    fn a_rebounding_collision_is_found_from_its_way_out() {
        // The same elastic collision seen on the way out (rate < 0) as on the way in.
        let impact = beads(1.0);
        let speed = 2.0;
        let largest = impact.elastic_max_overlap(speed);
        let half = 0.5 * largest;
        let rate = (speed * speed - impact.stored_speed_squared(half)).sqrt();
        let out = impact.follow(half, -rate);
        assert!((out.max_overlap - largest).abs() < 1e-6 * largest);
        assert!((out.approach_speed - speed).abs() < 1e-6 * speed);
    }

    #[test]
    fn damped_collision_is_shallower_self_similar_and_reversible() {
        let impact = beads(0.3);
        let speed = 3.0;
        let collision = impact.follow(0.0, speed);
        // Damping takes energy during the compression: shallower than the elastic impact.
        assert!(collision.max_overlap < impact.elastic_max_overlap(speed));
        // From a state part-way in, the same collision is found both ways.
        let (mut x, mut v) = (0.0, speed);
        let h = 0.25 * collision.compression_time / 1000.0;
        for _ in 0..1000 {
            (x, v) = impact.runge_kutta((x, v), h);
        }
        let found = impact.follow(x, v);
        // The dashpot grows as delta^(1/4) from first touch, which costs Runge-Kutta its order
        // there: agreement to 1e-4 rather than 1e-6.
        assert!((found.approach_speed - speed).abs() < 1e-4 * speed);
        assert!((found.max_overlap - collision.max_overlap).abs() < 1e-4 * collision.max_overlap);
        // Stiffening by the factor for half the overlap halves it (self-similarity).
        let factor =
            HertzImpact::stiffening_for(collision.max_overlap, 0.5 * collision.max_overlap);
        let stiffer = HertzImpact {
            effective_youngs_modulus: impact.effective_youngs_modulus * factor,
            ..impact
        };
        let half = stiffer.follow(0.0, speed).max_overlap;
        assert!((half - 0.5 * collision.max_overlap).abs() < 1e-4 * collision.max_overlap);
    }
}
