// probelessd: the illumination daemon.
#include "daemon.hpp"

int main(int argc, char** argv) { return probeless::service::run_probelessd(argc, argv); }
