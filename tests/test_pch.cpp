// The program that builds the unit tests' shared precompiled header (cmake/RatsimTesting.cmake);
// it does nothing.
int main() { return 0; }
