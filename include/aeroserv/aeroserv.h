/**
 * @file aeroserv.h
 * @brief Umbrella header of libaeroserv.
 */
#ifndef AEROSERV_AEROSERV_H
#define AEROSERV_AEROSERV_H

#include "aeroserv/common.h"
#include "aeroserv/version.h"
#include "aeroserv/geometry.h"
#include "aeroserv/mesh.h"
#include "aeroserv/case.h"
#include "aeroserv/flow.h"
#include "aeroserv/deform.h"
#include "aeroserv/structure.h"
#include "aeroserv/coupled.h"
#include "aeroserv/linflutter.h"
#include "aeroserv/filter.h"
#include "aeroserv/actuator.h"
#include "aeroserv/estimator.h"
#include "aeroserv/controller.h"
#include "aeroserv/identify.h"
#include "aeroserv/checkpoint.h"
#include "aeroserv/adaptive.h"
#include "aeroserv/closedloop.h"
#include "aeroserv/openloop.h"
#include "aeroserv/forced.h"
#include "aeroserv/flutter.h"
#include "aeroserv/case_bind.h"

#endif
