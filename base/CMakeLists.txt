# The floor every folder may use: the error type (Expected, Error, Status) and small pure helpers.
# Header-only; includes nothing of the project.
gyrogate_library(base)
