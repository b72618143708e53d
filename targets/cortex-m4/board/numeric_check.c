/* The numeric fallback (mbgen_numeric.h) on the Cortex-M4F, for comparison with mbgen's host
   runtime at the same state: every entry of M, b, tau, q'', C, dtau/dq and dtau/dq' printed
   bit for bit as "<result> <index> <hex>" (8 hex digits for float, 16 for double), then
   "done". The state is exact in float and double (multiples of 1/8), so both sides start from
   the same numbers: q_i = ((7 i + 3) mod 17 - 8) / 8, q'_i = ((5 i + 1) mod 13 - 6) / 4,
   q''_i = ((11 i + 2) mod 19 - 9) / 8, tau_i = ((3 i + 5) mod 11 - 5) / 2. */
#include <stdint.h>
#include <string.h>

#include "mbgen_numeric.h"
#include "semihosting.h"

enum { kDof = MBGEN_NUMERIC_DOF };

static mbgen_numeric_scalar q_[kDof], qd_[kDof], qdd_[kDof], tau_[kDof], out_[kDof];
static mbgen_numeric_scalar matrix_[kDof * kDof], matrix2_[kDof * kDof];

static void print(const char* name, const mbgen_numeric_scalar* x, int count) {
  int k;
  for (k = 0; k < count; ++k) {
    sh_write(name);
    sh_write(" ");
    sh_write_dec(k);
    sh_write(" ");
    if (sizeof(mbgen_numeric_scalar) == 8) {
      uint64_t bits;
      memcpy(&bits, &x[k], sizeof bits);
      sh_write_hex64(bits);
    } else {
      uint32_t bits;
      memcpy(&bits, &x[k], sizeof bits);
      sh_write_hex32(bits);
    }
    sh_newline();
  }
}

int main(void) {
  int i;
  const int n = kDof;
  for (i = 0; i < n; ++i) {
    q_[i] = (mbgen_numeric_scalar)(((7 * i + 3) % 17 - 8) / 8.0);
    qd_[i] = (mbgen_numeric_scalar)(((5 * i + 1) % 13 - 6) / 4.0);
    qdd_[i] = (mbgen_numeric_scalar)(((11 * i + 2) % 19 - 9) / 8.0);
    tau_[i] = (mbgen_numeric_scalar)(((3 * i + 5) % 11 - 5) / 2.0);
  }
  if (mbgen_numeric_init() != 0) {
    sh_write("error mbgen_numeric_init failed");
    sh_newline();
    sh_exit(1);
  }
  mbgen_numeric_mass_matrix(q_, matrix_);
  print("mass_matrix", matrix_, n * n);
  mbgen_numeric_bias(q_, qd_, out_);
  print("bias", out_, n);
  mbgen_numeric_inverse_dynamics(q_, qd_, qdd_, out_);
  print("inverse_dynamics", out_, n);
  mbgen_numeric_forward_dynamics(q_, qd_, tau_, out_);
  print("forward_dynamics", out_, n);
  mbgen_numeric_coriolis(q_, qd_, matrix_);
  print("coriolis", matrix_, n * n);
  mbgen_numeric_inverse_dynamics_derivatives(q_, qd_, qdd_, matrix_, matrix2_);
  print("dtau_dq", matrix_, n * n);
  print("dtau_dqd", matrix2_, n * n);
  sh_write("done");
  sh_newline();
  sh_exit(0);
}
