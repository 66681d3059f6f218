# Pure formats: gyro frames, checksums, the recording CSV. No I/O, no threads.
gyrogate_library(protocol DEPS gyrogate_base)
