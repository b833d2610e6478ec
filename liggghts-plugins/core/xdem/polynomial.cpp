// SPDX-License-Identifier: GPL-3.0-or-later
#include "polynomial.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace xdem {

Polynomial::Polynomial(std::vector<double> coefficients) : c_(std::move(coefficients)) {
  if (c_.empty()) throw std::invalid_argument("polynomial needs at least one coefficient");
  a_.resize(c_.size());
  for (std::size_t k = 0; k < c_.size(); ++k) a_[k] = c_[k] / double(k + 1);
}

double Polynomial::min_on(double Tlo, double Thi) const {
  double m = (*this)(Tlo);
  const int samples = 400;
  for (int k = 1; k <= samples; ++k) m = std::min(m, (*this)(Tlo + (Thi - Tlo) * k / samples));
  return m;
}

std::string Polynomial::str() const {
  std::ostringstream os;
  for (std::size_t k = 0; k < c_.size(); ++k) {
    if (k) os << " + ";
    os << c_[k];
    if (k == 1) os << " T";
    if (k > 1) os << " T^" << k;
  }
  return os.str();
}

}  // namespace xdem
