// probelessd: the illumination daemon.
#include "daemon.hpp"
#include "probeless/pipeline.hpp"

int main(int argc, char** argv) {
  probeless::bound_heap_growth();
  return probeless::service::run_probelessd(argc, argv);
}
