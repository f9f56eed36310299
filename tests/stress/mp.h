// A 160-bit MPFR number for reference evaluations in the stress tests: every double input is taken
// as exact and every operation is rounded to 160 bits (~48 digits), so the reference carries no
// error that matters at double precision.
#pragma once

#include <mpfr.h>

#include <utility>

namespace granjump::stress {

class Mp {
 public:
  static constexpr mpfr_prec_t bits = 160;
  Mp() { mpfr_init2(v_, bits); mpfr_set_zero(v_, 1); }
  Mp(double x) { mpfr_init2(v_, bits); mpfr_set_d(v_, x, MPFR_RNDN); }  // NOLINT: implicit on purpose
  Mp(const Mp& o) { mpfr_init2(v_, bits); mpfr_set(v_, o.v_, MPFR_RNDN); }
  Mp& operator=(const Mp& o) { mpfr_set(v_, o.v_, MPFR_RNDN); return *this; }
  ~Mp() { mpfr_clear(v_); }

  double to_double() const { return mpfr_get_d(v_, MPFR_RNDN); }
  mpfr_ptr get() { return v_; }
  mpfr_srcptr get() const { return v_; }

  friend Mp operator+(const Mp& a, const Mp& b) { Mp r; mpfr_add(r.v_, a.v_, b.v_, MPFR_RNDN); return r; }
  friend Mp operator-(const Mp& a, const Mp& b) { Mp r; mpfr_sub(r.v_, a.v_, b.v_, MPFR_RNDN); return r; }
  friend Mp operator*(const Mp& a, const Mp& b) { Mp r; mpfr_mul(r.v_, a.v_, b.v_, MPFR_RNDN); return r; }
  friend Mp operator/(const Mp& a, const Mp& b) { Mp r; mpfr_div(r.v_, a.v_, b.v_, MPFR_RNDN); return r; }
  friend Mp operator-(const Mp& a) { Mp r; mpfr_neg(r.v_, a.v_, MPFR_RNDN); return r; }
  friend bool operator<(const Mp& a, const Mp& b) { return mpfr_less_p(a.v_, b.v_); }
  friend bool operator>(const Mp& a, const Mp& b) { return mpfr_greater_p(a.v_, b.v_); }
  int sign() const { return mpfr_sgn(v_); }

  friend Mp sqrt(const Mp& a) { Mp r; mpfr_sqrt(r.v_, a.v_, MPFR_RNDN); return r; }
  friend Mp cos(const Mp& a) { Mp r; mpfr_cos(r.v_, a.v_, MPFR_RNDN); return r; }
  friend Mp tan(const Mp& a) { Mp r; mpfr_tan(r.v_, a.v_, MPFR_RNDN); return r; }
  friend Mp abs(const Mp& a) { Mp r; mpfr_abs(r.v_, a.v_, MPFR_RNDN); return r; }
  friend Mp pow(const Mp& a, const Mp& b) { Mp r; mpfr_pow(r.v_, a.v_, b.v_, MPFR_RNDN); return r; }

 private:
  mpfr_t v_;
};

// |got - ref| / |ref| as a double.
inline double relative_error(double got, const Mp& ref) { return (abs(Mp(got) - ref) / abs(ref)).to_double(); }

}  // namespace granjump::stress
