# Unit and property tests (GoogleTest) and image regressions (idiff), run by ctest.
