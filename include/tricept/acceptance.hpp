#pragma once
/// \file
/// Entry header of the acceptance layer: ISO 9283's pose characteristics, evaluated and predicted.

#include "tricept/acceptance/iso9283.hpp"
