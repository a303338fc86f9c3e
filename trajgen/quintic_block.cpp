#include "trajgen/quintic_block.hpp"

namespace quadtune {

QuinticBlock::Coefficients QuinticBlock::arrange(
    const std::array<const std::array<double, 6>*, 4>& c) {
  Coefficients k;
  for (std::size_t i = 0; i < 4; ++i) {
    const std::array<double, 6>& b = *c[i];
    k.q0[i] = b[0];
    k.q1[i] = b[1];
    k.q2[i] = b[2];
    k.q3[i] = b[3];
    k.q4[i] = b[4];
    k.q5[i] = b[5];
    k.c2x2[i] = 2.0 * b[2];
    k.c3x3[i] = 3.0 * b[3];
    k.c3x6[i] = 6.0 * b[3];
    k.c4x4[i] = 4.0 * b[4];
    k.c4x12[i] = 12.0 * b[4];
    k.c4x24[i] = 24.0 * b[4];
  }
  return k;
}

std::optional<QuinticBlock> QuinticBlock::from(const std::array<const QuinticSegment*, 4>& axes) {
  const double T = axes[0]->duration();
  for (const QuinticSegment* q : axes) {
    if (q->duration() != T || q->inv_duration() != axes[0]->inv_duration()) return std::nullopt;
  }
  QuinticBlock b;
  b.T_ = T;
  b.inv_T_ = axes[0]->inv_duration();
  b.about_start_ = arrange({&axes[0]->tau_coefficients(), &axes[1]->tau_coefficients(),
                            &axes[2]->tau_coefficients(), &axes[3]->tau_coefficients()});
  b.about_end_ = arrange({&axes[0]->u_coefficients(), &axes[1]->u_coefficients(),
                          &axes[2]->u_coefficients(), &axes[3]->u_coefficients()});
  return b;
}

}  // namespace quadtune
