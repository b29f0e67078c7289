# Fails a ctest case with a message: `cmake -DMESSAGE=... -P fail.cmake`.
message(FATAL_ERROR "${MESSAGE}")
