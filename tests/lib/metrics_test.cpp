#include "spherig/metrics.h"
