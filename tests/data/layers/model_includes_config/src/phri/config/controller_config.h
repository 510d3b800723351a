// config/ may include model/.
#pragma once

#include "phri/model/bad.h"
