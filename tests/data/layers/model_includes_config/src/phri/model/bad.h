// A model header that includes config/: IncludeLayers must refuse it.
#pragma once

#include "phri/config/controller_config.h"
#include "phri/model/good.h"
