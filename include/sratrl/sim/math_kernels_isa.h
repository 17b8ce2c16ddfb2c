// The per-ISA kernels behind math_kernels.h's Batch* functions (internal: math_kernels.cc dispatches to them after
// its run-time CPU checks; tests call them directly to compare the forms).
#pragma once

#include "sratrl/sim/math_kernels.h"
#include "sratrl/sim/params.h"

namespace sratrl::sim {

namespace avx2 {  // math_kernels_avx2.cc, compiled with -mavx2
void Steering(const ControllerParams& c, double half_length, int n, const double* r, const double* heading,
              const double* speed, double* out, double* half_tan);
void BicycleRates(double half_length, int n, const BicycleInputs& in, double* vx, double* vy, double* w);
void SinCos(int n, const int* idx, const double* heading, double* c, double* s);
void FreeRoad(double comfort_acc, int n, const double* speed, const double* v0, const double* delta, double* out,
              double* log_ratio);
bool OwnLaneIdm(const IdmParams& p, double two_sqrt_ab, int n, const OwnLaneInputs& in, double* out);
}  // namespace avx2

namespace avx512 {  // math_kernels_avx512.cc, compiled with -mavx512f
void FreeRoad(double comfort_acc, int n, const double* speed, const double* v0, const double* delta, double* out,
              double* log_ratio);
}  // namespace avx512

}  // namespace sratrl::sim
