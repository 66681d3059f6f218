# The operating system once: file descriptors, read results, pseudo-terminals, child processes,
# errno text. Used by gateway/, calib/, config/ (errno text), bench/ and the tests; never by
# protocol/ or model/.
gyrogate_library(posix DEPS gyrogate_base)
