#pragma once
// Tables of smooth functions on uniform grids, interpolated by (bi)cubic Hermite polynomials whose
// node slopes come from fourth-order differences of the node values (central inside, one-sided at
// the two nodes next to each end, so f is never evaluated outside the range - a table may end at a
// kink or at a physical limit). The interpolant is C1 (Newton iterations and finite-difference
// Jacobians see no jumps in slope), accurate to O(h^4), and its derivatives are analytic.
#include <functional>
#include <vector>

namespace granshock {
namespace continuum {

class Table1D {
public:
    Table1D() = default;
    // Tabulate f on x0 + i h, i = 0..n-1 (n >= 5).
    Table1D(double x0, double x1, int n, const std::function<double(double)>& f);
    // From the n node values f(x0 + i h) directly.
    Table1D(double x0, double x1, std::vector<double> values);
    bool contains(double x) const { return x >= x0_ && x <= x1_; }
    double lo() const { return x0_; }
    double hi() const { return x1_; }
    // Value and derivative at x in [lo, hi] (throws std::out_of_range outside).
    double operator()(double x, double* dfdx = nullptr) const;

private:
    double x0_ = 0, x1_ = 0, h_ = 1;
    int n_ = 0;
    std::vector<double> f_, d_; // values and slopes at the n nodes
};

class Table2D {
public:
    Table2D() = default;
    // Tabulate f on the nx x ny grid of [x0, x1] x [y0, y1] (nx, ny >= 5).
    Table2D(double x0, double x1, int nx, double y0, double y1, int ny,
            const std::function<double(double, double)>& f);
    // From node values directly, values[ix * ny + iy].
    Table2D(double x0, double x1, int nx, double y0, double y1, int ny, std::vector<double> values);
    bool contains(double x, double y) const { return x >= x0_ && x <= x1_ && y >= y0_ && y <= y1_; }
    // Value and both partial derivatives (throws std::out_of_range outside the grid).
    double operator()(double x, double y, double* dfdx = nullptr, double* dfdy = nullptr) const;

private:
    double x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0, hx_ = 1, hy_ = 1;
    int nx_ = 0, ny_ = 0;
    std::vector<double> f_, fx_, fy_, fxy_; // [ix * ny + iy]
};

} // namespace continuum
} // namespace granshock
