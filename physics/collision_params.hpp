#pragma once
// The parameters of one kind of contact (grain-grain, or grain-wall) in Walton's model
// (docs/physics.md §2).

namespace granshock {

struct CollisionParams {
    double e0 = 0.9;     // normal restitution at high impact speed, in [0, 1]
    double mu = 0.0;     // Coulomb friction, >= 0
    double beta0 = -1.0; // maximum tangential restitution, in [-1, 1]
    // A contact kind is frictionless when it can never change spin or tangential velocity.
    bool frictionless() const { return mu == 0.0 || beta0 == -1.0; }
};

} // namespace granshock
