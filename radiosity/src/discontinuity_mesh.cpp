#include "penumbra/radiosity/discontinuity_mesh.hpp"
