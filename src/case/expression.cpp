#include "case/expression.hpp"

#include <muParser.h>

#include <stdexcept>

namespace mlsph::detail {

struct Expression::Impl {
    mu::Parser parser;
    // muParser binds variables by address: the values live here and are set before each Eval.
    double x = 0.0, y = 0.0, z = 0.0;
};

Expression::Expression(const std::string& text, int dimension)
    : text_(text), impl_(std::make_unique<Impl>()) {
    try {
        impl_->parser.DefineVar("x", &impl_->x);
        impl_->parser.DefineVar("y", &impl_->y);
        if (dimension == 3)
            impl_->parser.DefineVar("z", &impl_->z);
        impl_->parser.SetExpr(text);
        // Eval compiles the expression: syntax errors and unknown names show up here.
        (void)impl_->parser.Eval();
        if (impl_->parser.GetNumResults() != 1)
            throw std::invalid_argument("one expression expected, got " +
                                        std::to_string(impl_->parser.GetNumResults()) +
                                        " separated by commas");
    } catch (const mu::Parser::exception_type& e) {
        throw std::invalid_argument(e.GetMsg());
    }
}

Expression::~Expression() = default;
Expression::Expression(Expression&&) noexcept = default;
Expression& Expression::operator=(Expression&&) noexcept = default;

double Expression::operator()(double x, double y, double z) const {
    impl_->x = x;
    impl_->y = y;
    impl_->z = z;
    try {
        return impl_->parser.Eval();
    } catch (const mu::Parser::exception_type& e) {
        throw std::invalid_argument(e.GetMsg());
    }
}

} // namespace mlsph::detail
