// SPDX-License-Identifier: GPL-3.0-or-later
// A property as a polynomial in absolute temperature, p(T) = sum_k c_k T^k.
// A single coefficient is a constant property; the energy needs the exact
// integral of c_p, which a polynomial gives in closed form.
#pragma once
#include <string>
#include <vector>

namespace xdem {

class Polynomial {
 public:
  Polynomial() : c_{0.0}, a_{0.0} {}
  explicit Polynomial(double constant) : c_{constant}, a_{constant} {}
  explicit Polynomial(std::vector<double> coefficients);

  // Horner; a constant (most properties) without the loop.  Evaluated per cell and stage,
  // so kept cheap: the antiderivative's coefficients c_k / (k + 1) are divided once.
  double operator()(double T) const {
    if (c_.size() == 1) return c_[0];
    double v = 0.0;
    for (std::size_t k = c_.size(); k-- > 0;) v = v * T + c_[k];
    return v;
  }
  // Integral from T0 to T1.
  double integral(double T0, double T1) const {
    return antiderivative(T1) - antiderivative(T0);
  }
  bool is_constant() const { return c_.size() == 1; }
  const std::vector<double>& coefficients() const { return c_; }
  // Smallest value on [Tlo, Thi] sampled finely; used to validate positivity.
  double min_on(double Tlo, double Thi) const;
  std::string str() const;

 private:
  double antiderivative(double T) const {
    if (a_.size() == 1) return a_[0] * T;
    double v = 0.0;
    for (std::size_t k = a_.size(); k-- > 0;) v = v * T + a_[k];
    return v * T;
  }
  std::vector<double> c_;
  std::vector<double> a_;  // c_k / (k + 1)
};

}  // namespace xdem
