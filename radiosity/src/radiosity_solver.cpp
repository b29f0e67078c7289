#include "penumbra/radiosity/radiosity_solver.hpp"
