// Renumbering the particles along the cell order, once a cycle (md/simulation.cpp): neighbours in space
// become neighbours in memory.
#include "md/engine.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "md/engine_detail.hpp"

namespace granshock::md {

template <bool F>
void Engine<F>::reorder() {
    // Order along a Z-order (Morton) curve through the cells: particles that share a cell, and
    // mostly those of neighbouring cells in all three directions, become neighbours in memory.
    auto spread = [](std::uint64_t x) { // the bits of x moved to every third position
        x &= 0x1fffff;
        x = (x | x << 32) & 0x1f00000000ffffULL;
        x = (x | x << 16) & 0x1f0000ff0000ffULL;
        x = (x | x << 8) & 0x100f00f00f00f00fULL;
        x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
        x = (x | x << 2) & 0x1249249249249249ULL;
        return x;
    };
    std::vector<std::uint64_t> key(static_cast<std::size_t>(n_));
    for (int i = 0; i < n_; ++i) {
        const int c = cell_[static_cast<std::size_t>(i)];
        const auto ix = static_cast<std::uint64_t>(c % nx_), iy = static_cast<std::uint64_t>((c / nx_) % ny_),
                   iz = static_cast<std::uint64_t>(c / (nx_ * ny_));
        key[static_cast<std::size_t>(i)] = spread(ix) | spread(iy) << 1 | spread(iz) << 2;
    }
    std::vector<int> order(static_cast<std::size_t>(n_));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)];
    });
    // Stream everyone to now so the renumbered state starts from one time.
    for (int i = 0; i < n_; ++i) stream(i, now_);
    std::vector<Particle> np(static_cast<std::size_t>(n_));
    std::vector<Vec3> nw;
    std::vector<double> nt;
    std::vector<Event> nev(static_cast<std::size_t>(n_));
    std::vector<int> ncell(static_cast<std::size_t>(n_));
    for (int k = 0; k < n_; ++k) {
        const auto o = static_cast<std::size_t>(order[static_cast<std::size_t>(k)]);
        np[static_cast<std::size_t>(k)] = part_[o];
        nev[static_cast<std::size_t>(k)] = ev_[o];
        ncell[static_cast<std::size_t>(k)] = cell_[o];
    }
    if constexpr (F) {
        nw.resize(static_cast<std::size_t>(n_));
        for (int k = 0; k < n_; ++k) nw[static_cast<std::size_t>(k)] = spin_[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
        spin_.swap(nw);
    }
    if (!t_last_.empty()) {
        nt.resize(static_cast<std::size_t>(n_));
        for (int k = 0; k < n_; ++k) nt[static_cast<std::size_t>(k)] = t_last_[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
        t_last_.swap(nt);
    }
    part_.swap(np);
    std::fill(head_.begin(), head_.end(), -1);
    for (int k = n_ - 1; k >= 0; --k) {
        cell_insert(k, ncell[static_cast<std::size_t>(k)]);
        count_[static_cast<std::size_t>(k)] = 0; // all predictions are renewed below
        nev[static_cast<std::size_t>(k)].type = EventType::none;
        ev_[static_cast<std::size_t>(k)] = nev[static_cast<std::size_t>(k)];
    }
    clear_schedule();
    for (int i = 0; i < n_; ++i) predict(i);
}

// The members defined here, for both paths (the class itself is instantiated in engine.cpp).
template void Engine<false>::reorder();
template void Engine<true>::reorder();

} // namespace granshock::md
