# The physics both engines share, free of I/O (it links nothing but the C++ library): the collision
# parameters, the scalar parts of Walton's collision rule with the restitution law e(v) and the sphere's
# inertia factor K, and the radial distribution at contact g0 (docs/physics.md §§2–3). The MD engine, the
# continuum's closures and friction averages, and the shock diagnostics' sound speed all take them from
# here, so each formula exists once.
# Header-only: the MD's collision rule must inline into its event loop, and the closures' g0 into theirs.
add_library(granshock_physics INTERFACE)
