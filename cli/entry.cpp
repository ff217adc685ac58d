// relief's main(): everything is in relief_main (cli/main.cpp), which the tests also run.
#include "cli/commands.h"

int main(int argc, char** argv) { return relief::cli::relief_main(argc, argv); }
