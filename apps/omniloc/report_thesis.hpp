#pragma once
// The thesis's own numbers that `omniloc report` sets beside the reproduction, in one place.
//
// Source: "Research of a Position Estimator for a Wheel-based Mobile Platform" (2005), as
// restated in ../shared/docs/thesis-model.md and extracted in ../shared/seed/. Table 2.1's
// values live with the experiment (src/experiments/table_2_1.cpp, Table21Row::thesis_*), which
// has always carried them. The extracted text stops inside Section 5.8: Chapter 6 (Tables
// 6.1-6.3, Figs. 6.1-6.5) survives as titles only, so there are no thesis values for it.
// SI units throughout (m, rad, s) unless a name says otherwise.

#include <array>

namespace omniloc::cli::thesis {

/// Fig. 2.3a/b and 2.4a/b: one IWC run on the R = 1.75 m circle, end error in the world frame.
struct SingleRun {
  double ex_m, ey_m, epsi_deg;
};
inline constexpr SingleRun kFig23Averaging{0.094, 0.598, 19.2};
inline constexpr SingleRun kFig23Lsq{0.024, 0.327, 10.6};

/// One axis of a Table 3.1 row: mean, s^2, s, m2 of the end error, Vo from it, and the
/// simulated (model) variance at the implemented Vo = 1.4e-4.
struct MomentAxis {
  double mean, s2, s, m2, Vo, model;
};
/// A row of Table 3.1 (straight line motion): track length [m], speed [m/s], x, y, psi.
struct StraightRow {
  double length_m, speed_mps;
  std::array<MomentAxis, 3> axes;
};
inline constexpr std::array<StraightRow, 4> kTable31{{
    {4.0,
     0.2,
     {{{-4.980e-03, 1.236e-05, 3.515e-03, 3.593e-05, 3.438e-05, 1.334e-04},
       {6.874e-02, 6.996e-04, 2.645e-02, 5.355e-03, 1.271e-04, 5.366e-03},
       {2.705e-02, 9.078e-05, 9.528e-03, 8.132e-04, 1.124e-04, 9.192e-04}}}},
    {4.0,
     0.6,
     {{{-2.284e-03, 1.843e-05, 4.293e-03, 2.180e-05, 2.078e-05, 1.514e-04},
       {7.542e-02, 4.110e-04, 2.027e-02, 6.057e-03, 1.419e-04, 6.043e-03},
       {2.411e-02, 2.555e-04, 1.599e-02, 8.110e-04, 1.116e-04, 1.030e-03}}}},
    {4.0,
     1.0,
     {{{-3.343e-03, 2.242e-05, 4.735e-03, 3.136e-05, 2.988e-05, 1.512e-04},
       {7.155e-02, 1.120e-03, 3.346e-02, 6.127e-03, 1.436e-04, 6.026e-03},
       {2.824e-02, 1.849e-04, 1.360e-02, 9.641e-04, 1.327e-04, 1.033e-03}}}},
    {8.0,
     0.2,
     {{{1.365e-04, 2.077e-05, 4.558e-03, 1.871e-05, 9.350e-06, 2.381e-04},
       {1.753e-01, 8.977e-04, 2.996e-02, 3.154e-02, 1.065e-04, 3.270e-02},
       {4.265e-02, 4.360e-05, 6.603e-03, 1.858e-03, 1.341e-04, 1.494e-03}}}},
}};
/// Vo from the lateral and heading errors of the straights (Sec. 3.1.3), and the value used.
inline constexpr double kVoLow = 1.065e-4;
inline constexpr double kVoHigh = 1.436e-4;
inline constexpr double kVoUsed = 1.4e-4;

/// Table 3.2 (circle R = 1 m, 0.3 m/s, AWC, 5 ccw + 5 cw), per axis x, y, psi: means and s^2
/// per direction, the mean and m2 of all ten, and the model's variance at Vo = 1.4e-4.
struct CircleAxis {
  double mean_ccw, s2_ccw, mean_cw, s2_cw, mean_all, m2_all, model;
};
inline constexpr std::array<CircleAxis, 3> kTable32{{
    {5.675e-02, 3.122e-04, -2.610e-02, 1.782e-04, 1.532e-02, 2.135e-03, 2.276e-03},
    {-3.190e-03, 2.483e-07, 2.754e-03, 7.292e-06, -2.180e-04, 1.171e-05, 6.894e-04},
    {6.214e-02, 3.417e-04, 2.641e-02, 9.613e-05, 4.427e-02, 2.444e-03, 1.558e-03},
}};

/// Table 3.3: Kg at 0.16 and 0.30 rad/s, ccw and cw; the value used.
struct ScaleRow {
  double yaw_rate_radps;
  bool ccw;
  double kg;
};
inline constexpr std::array<ScaleRow, 4> kTable33{
    {{0.16, true, 0.9734}, {0.16, false, 0.9832}, {0.30, true, 0.9898}, {0.30, false, 0.9874}}};
inline constexpr double kKgUsed = 0.9835;

/// Table 3.4: end-heading error of the gyro alone per yaw rate: mean, s^2, s, Vbar_g.
struct RateNoiseRow {
  double yaw_rate_radps, mean_rad, s2_rad2, s_rad, Vbar_g;
};
inline constexpr std::array<RateNoiseRow, 2> kTable34{
    {{0.16, 0.0314, 0.0057, 0.0755, 8.989e-4}, {0.30, 0.0077, 0.0015, 0.0389, 2.374e-4}}};
inline constexpr double kVbarGUsed = 5e-4;

/// Sec. 3.2.2 (3.17): the standstill regression's residual variance [(rad/s)^2], Fig. 3.1.
inline constexpr double kGyroRestSigma2 = 1.184e-4;

}  // namespace omniloc::cli::thesis
