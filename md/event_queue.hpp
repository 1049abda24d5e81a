#pragma once
// The event calendar: one pending event time per particle, earliest first. The queue knows nothing
// of physics; it maps particle index -> time and answers "who is next". Ties are broken by particle
// index so runs are deterministic. Times of +infinity are allowed (a particle with nothing ahead).
//
// HeapQueue: an indexed binary min-heap (update = sift up or down, O(log N)).
#include <cstdint>
#include <limits>
#include <vector>

namespace granshock::md {

class HeapQueue {
public:
    void init(int n) {
        heap_.resize(static_cast<std::size_t>(n));
        pos_.resize(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
            heap_[static_cast<std::size_t>(i)] = {std::numeric_limits<double>::infinity(), i};
            pos_[static_cast<std::size_t>(i)] = i;
        }
    }
    int size() const { return static_cast<int>(heap_.size()); }
    int top() const { return heap_[0].id; }
    double top_time() const { return heap_[0].t; }
    double time_of(int i) const { return heap_[static_cast<std::size_t>(pos_[static_cast<std::size_t>(i)])].t; }

    void update(int i, double t) {
        int k = pos_[static_cast<std::size_t>(i)];
        const double old = heap_[static_cast<std::size_t>(k)].t;
        heap_[static_cast<std::size_t>(k)].t = t;
        if (less(t, i, old, i)) sift_up(k);
        else sift_down(k);
    }
    // Subtract dt from every time. Rounding is monotone, so the heap order survives unchanged.
    void shift(double dt) {
        for (auto& n : heap_) n.t -= dt;
    }
    // Storage in bytes per particle (for the memory report).
    static constexpr double bytes_per_particle() { return sizeof(Node) + sizeof(int); }

private:
    struct Node {
        double t;
        int id;
    };
    static bool less(double ta, int a, double tb, int b) { return ta < tb || (ta == tb && a < b); }
    bool less_node(const Node& a, const Node& b) const { return less(a.t, a.id, b.t, b.id); }
    void place(int k, const Node& n) {
        heap_[static_cast<std::size_t>(k)] = n;
        pos_[static_cast<std::size_t>(n.id)] = k;
    }
    void sift_up(int k) {
        const Node n = heap_[static_cast<std::size_t>(k)];
        while (k > 0) {
            const int p = (k - 1) >> 1;
            if (!less_node(n, heap_[static_cast<std::size_t>(p)])) break;
            place(k, heap_[static_cast<std::size_t>(p)]);
            k = p;
        }
        place(k, n);
    }
    void sift_down(int k) {
        const int n_ = static_cast<int>(heap_.size());
        const Node n = heap_[static_cast<std::size_t>(k)];
        for (;;) {
            int c = 2 * k + 1;
            if (c >= n_) break;
            if (c + 1 < n_ && less_node(heap_[static_cast<std::size_t>(c + 1)], heap_[static_cast<std::size_t>(c)])) ++c;
            if (!less_node(heap_[static_cast<std::size_t>(c)], n)) break;
            place(k, heap_[static_cast<std::size_t>(c)]);
            k = c;
        }
        place(k, n);
    }
    std::vector<Node> heap_;
    std::vector<int> pos_;
};

} // namespace granshock::md
