#pragma once
// TireModelVariant and make_tire() now live in the tire registry (tire_registry.hpp); this header stays
// for the includes that name it.

#include "emulator/tires/tire_registry.hpp"
