#include "continuum/table.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace granshock {
namespace continuum {

namespace {

// Fourth-order first difference (times h) at node i of n values f(k) = f[k * stride]: central
// inside, the one-sided five-point stencils at the two nodes next to each end.
template <class F>
double diff4(const F& f, int i, int n) {
    if (i >= 2 && i <= n - 3) return (f(i - 2) - 8.0 * f(i - 1) + 8.0 * f(i + 1) - f(i + 2)) / 12.0;
    if (i == 0) return (-25.0 * f(0) + 48.0 * f(1) - 36.0 * f(2) + 16.0 * f(3) - 3.0 * f(4)) / 12.0;
    if (i == 1) return (-3.0 * f(0) - 10.0 * f(1) + 18.0 * f(2) - 6.0 * f(3) + f(4)) / 12.0;
    const int m = n - 1;
    if (i == m - 1)
        return (3.0 * f(m) + 10.0 * f(m - 1) - 18.0 * f(m - 2) + 6.0 * f(m - 3) - f(m - 4)) / 12.0;
    return (25.0 * f(m) - 48.0 * f(m - 1) + 36.0 * f(m - 2) - 16.0 * f(m - 3) + 3.0 * f(m - 4)) / 12.0;
}

// Cubic Hermite basis on s in [0, 1] and its derivative.
struct Basis {
    double h00, h10, h01, h11;     // values
    double dh00, dh10, dh01, dh11; // d/ds
};
Basis basis(double s) {
    const double s2 = s * s, s3 = s2 * s;
    return {2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2,
            6 * s2 - 6 * s,      3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s};
}

// Cell index and local coordinate of x on a grid of n nodes from x0 with spacing h.
void locate(double x, double x0, double h, int n, int& i, double& s) {
    const double u = (x - x0) / h;
    i = std::clamp(static_cast<int>(std::floor(u)), 0, n - 2);
    s = u - i;
}

[[noreturn]] void out_of_range(const char* who, double x, double lo, double hi) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": argument " << x << " outside the tabulated range [" << lo << ", " << hi << "]";
    throw std::out_of_range(os.str());
}

void check_grid(const char* who, double a, double b, int n) {
    if (n < 5 || !(b > a)) {
        std::ostringstream os;
        os << who << ": needs at least 5 nodes on a non-empty range, got n = " << n << " on [" << a
           << ", " << b << "]";
        throw std::invalid_argument(os.str());
    }
}

} // namespace

namespace {
std::vector<double> sample1(double x0, double x1, int n, const std::function<double(double)>& f) {
    check_grid("Table1D", x0, x1, n);
    const double h = (x1 - x0) / (n - 1);
    std::vector<double> v(n);
    for (int i = 0; i < n; ++i) v[i] = f(i == n - 1 ? x1 : x0 + i * h);
    return v;
}
std::vector<double> sample2(double x0, double x1, int nx, double y0, double y1, int ny,
                            const std::function<double(double, double)>& f) {
    check_grid("Table2D (x)", x0, x1, nx);
    check_grid("Table2D (y)", y0, y1, ny);
    const double hx = (x1 - x0) / (nx - 1), hy = (y1 - y0) / (ny - 1);
    std::vector<double> v(static_cast<std::size_t>(nx) * ny);
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j)
            v[static_cast<std::size_t>(i) * ny + j] =
                f(i == nx - 1 ? x1 : x0 + i * hx, j == ny - 1 ? y1 : y0 + j * hy);
    return v;
}
} // namespace

Table1D::Table1D(double x0, double x1, int n, const std::function<double(double)>& f)
    : Table1D(x0, x1, sample1(x0, x1, n, f)) {}

Table1D::Table1D(double x0, double x1, std::vector<double> values)
    : x0_(x0), x1_(x1), n_(static_cast<int>(values.size())), f_(std::move(values)) {
    check_grid("Table1D", x0, x1, n_);
    h_ = (x1 - x0) / (n_ - 1);
    d_.resize(n_);
    const auto F = [this](int k) { return f_[k]; };
    for (int i = 0; i < n_; ++i) d_[i] = diff4(F, i, n_) / h_;
}

double Table1D::operator()(double x, double* dfdx) const {
    if (!(x >= x0_ && x <= x1_)) out_of_range("Table1D", x, x0_, x1_);
    int i;
    double s;
    locate(x, x0_, h_, n_, i, s);
    const Basis b = basis(s);
    const double v = b.h00 * f_[i] + b.h10 * h_ * d_[i] + b.h01 * f_[i + 1] + b.h11 * h_ * d_[i + 1];
    if (dfdx)
        *dfdx = (b.dh00 * f_[i] + b.dh10 * h_ * d_[i] + b.dh01 * f_[i + 1] + b.dh11 * h_ * d_[i + 1]) / h_;
    return v;
}

Table2D::Table2D(double x0, double x1, int nx, double y0, double y1, int ny,
                 const std::function<double(double, double)>& f)
    : Table2D(x0, x1, nx, y0, y1, ny, sample2(x0, x1, nx, y0, y1, ny, f)) {}

Table2D::Table2D(double x0, double x1, int nx, double y0, double y1, int ny, std::vector<double> values)
    : x0_(x0), x1_(x1), y0_(y0), y1_(y1), nx_(nx), ny_(ny), f_(std::move(values)) {
    check_grid("Table2D (x)", x0, x1, nx);
    check_grid("Table2D (y)", y0, y1, ny);
    const std::size_t sz = static_cast<std::size_t>(nx) * ny;
    if (f_.size() != sz) throw std::invalid_argument("Table2D: node values do not match nx * ny");
    hx_ = (x1 - x0) / (nx - 1);
    hy_ = (y1 - y0) / (ny - 1);
    fx_.resize(sz);
    fy_.resize(sz);
    fxy_.resize(sz);
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) {
            fy_[i * ny + j] = diff4([&](int k) { return f_[i * ny + k]; }, j, ny) / hy_;
            fx_[i * ny + j] = diff4([&](int k) { return f_[k * ny + j]; }, i, nx) / hx_;
        }
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j)
            fxy_[i * ny + j] = diff4([&](int k) { return fy_[k * ny + j]; }, i, nx) / hx_;
}

double Table2D::operator()(double x, double y, double* dfdx, double* dfdy) const {
    if (!(x >= x0_ && x <= x1_)) out_of_range("Table2D (x)", x, x0_, x1_);
    if (!(y >= y0_ && y <= y1_)) out_of_range("Table2D (y)", y, y0_, y1_);
    int i, j;
    double s, t;
    locate(x, x0_, hx_, nx_, i, s);
    locate(y, y0_, hy_, ny_, j, t);
    const Basis a = basis(s), b = basis(t);
    // value-basis and slope-basis weights for the two x and two y nodes
    const double ax[2] = {a.h00, a.h01}, axs[2] = {a.h10 * hx_, a.h11 * hx_};
    const double dax[2] = {a.dh00 / hx_, a.dh01 / hx_}, daxs[2] = {a.dh10, a.dh11};
    const double by[2] = {b.h00, b.h01}, bys[2] = {b.h10 * hy_, b.h11 * hy_};
    const double dby[2] = {b.dh00 / hy_, b.dh01 / hy_}, dbys[2] = {b.dh10, b.dh11};
    double v = 0, vx = 0, vy = 0;
    for (int p = 0; p < 2; ++p)
        for (int q = 0; q < 2; ++q) {
            const std::size_t k = static_cast<std::size_t>(i + p) * ny_ + (j + q);
            v += ax[p] * by[q] * f_[k] + axs[p] * by[q] * fx_[k] + ax[p] * bys[q] * fy_[k] +
                 axs[p] * bys[q] * fxy_[k];
            vx += dax[p] * by[q] * f_[k] + daxs[p] * by[q] * fx_[k] + dax[p] * bys[q] * fy_[k] +
                  daxs[p] * bys[q] * fxy_[k];
            vy += ax[p] * dby[q] * f_[k] + axs[p] * dby[q] * fx_[k] + ax[p] * dbys[q] * fy_[k] +
                  axs[p] * dbys[q] * fxy_[k];
        }
    if (dfdx) *dfdx = vx;
    if (dfdy) *dfdy = vy;
    return v;
}

} // namespace continuum
} // namespace granshock
