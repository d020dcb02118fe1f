/* <elsa/elsa.h> in a source or build tree (-I lib, as pkg-config's
 * elsa-uninstalled gives): the umbrella header itself is lib/elsa.h,
 * installed as include/elsa/elsa.h.  Not installed. */
#include "../elsa.h"
