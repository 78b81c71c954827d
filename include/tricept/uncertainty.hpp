#pragma once
/// \file
/// Entry header of layer 3 (with layers 0-2): the error model, the sensitivity of the end point
/// by the paper's closed form (eq. 20, Eigen only) or by Ceres autodiff and the implicit function
/// theorem (the five inputs or all 31 deviations), the GUM propagation U_y = A U_x A^T (eq. 21),
/// type-B evaluation, coverage factors and regions, the uncertainty budget, and the stiffness at a
/// pose (the virtual-joint model: the tool point's compliance and deflection under loads). In compiled mode
/// (`tricept::compiled`) the autodiff routes are declarations only.

#include "tricept/kinematics.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/uncertainty/type_b.hpp"
#include "tricept/uncertainty/sensitivity.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/uncertainty/model_propagation.hpp"
#include "tricept/uncertainty/registration.hpp"
#include "tricept/uncertainty/coverage.hpp"
#include "tricept/uncertainty/budget.hpp"
#include "tricept/uncertainty/random.hpp"
#include "tricept/stiffness/loads.hpp"
#include "tricept/stiffness/stiffness.hpp"
#include "tricept/autodiff/sensitivity.hpp"
#include "tricept/autodiff/full_sensitivity.hpp"
