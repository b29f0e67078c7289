// A Monte Carlo path tracer (work in progress).
#pragma once
