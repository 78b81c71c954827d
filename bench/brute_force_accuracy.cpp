// Brute force against the sweep at matched accuracy: all 99 sweep functions on an n^3 grid over the
// paper's cube (one thread), and the worst error of the grid's extrema relative to each function's
// range, taking the converged sweep as the truth. Run: build/bench/tricept_brute_force_accuracy
#include "tricept/model/paper.hpp"
#include "tricept/sweep/sweep.hpp"
#include <chrono>
#include <cstdio>
using namespace tricept;
int main(){
  CircularDesign d; auto U=paper_input_covariance(); Cube c{Eigen::Vector3d(2,0,685),158.6};
  auto r=sweep_cube(d,U,c);
  auto g=make_geometry(d); FunctionValues fv; const SweepModel model=paper_sweep_model(d,U);
  for(int n: {41, 81, 161, 321}) {
    std::array<double,99> lo, hi; lo.fill(1e300); hi.fill(-1e300);
    auto t0=std::chrono::steady_clock::now();
    for(int i=0;i<n;i++)for(int j=0;j<n;j++)for(int k=0;k<n;k++){ Eigen::Vector3d Q=c.lower()+c.side*Eigen::Vector3d(i,j,k)/(n-1);
      auto ik=inverse_kinematics(g,Q); evaluate_sweep_functions(model,ik.trig,ik.pose.z,fv);
      for(int f=0;f<99;f++){lo[f]=std::min(lo[f],fv.value[f]);hi[f]=std::max(hi[f],fv.value[f]);}}
    double dt=std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count();
    double worst=0; int wf=0;
    for(int f=0;f<99;f++){ double scale=std::max({std::abs(r.min[f].value),std::abs(r.max[f].value),r.max[f].value-r.min[f].value});
      double e=std::max(std::abs(lo[f]-r.min[f].value),std::abs(hi[f]-r.max[f].value))/scale; if(e>worst){worst=e;wf=f;}}
    printf("n=%d  %.3f s (1 thread)  worst relative error %.3g (function %d)\n",n,dt,worst,wf);
  }
}
