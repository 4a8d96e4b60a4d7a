// mlsph-run: placeholder until the solver lands (issue 3).
#include <mlsph/version.hpp>

#include <cstdio>

int main() {
    std::printf("mlsph-run %s\n", mlsph::version_string);
    return 0;
}
