#pragma once
// Analytic initial fields in case files: one expression of x, y (and z in 3D) per component,
// compiled once by muParser and evaluated at each particle. Private to the library: muParser
// never appears in a public header.
#include <memory>
#include <string>

namespace mlsph::detail {

/// A compiled scalar expression f(x, y[, z]). The variables are x, y and, in 3D, z; muParser's
/// constants _pi and _e and its functions (sin, cos, exp, sqrt, ...) are available.
class Expression {
public:
    /// Compiles text for the given dimension (2: x, y; 3: x, y, z) and evaluates it once at
    /// the origin; throws std::invalid_argument with muParser's message if it is not valid
    /// (unknown variable, syntax error).
    Expression(const std::string& text, int dimension);
    ~Expression();
    Expression(Expression&&) noexcept;
    Expression& operator=(Expression&&) noexcept;

    double operator()(double x, double y, double z = 0.0) const;
    const std::string& text() const { return text_; }

private:
    struct Impl;
    std::string text_;
    std::unique_ptr<Impl> impl_;
};

} // namespace mlsph::detail
