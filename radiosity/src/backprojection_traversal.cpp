#include "penumbra/radiosity/backprojection_traversal.hpp"
