#include "penumbra/renderer/path_tracer.hpp"
