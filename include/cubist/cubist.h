// cubist: cubic stylization of triangle meshes (Liu and Jacobson 2019). Everything a caller
// needs: the solver and the one-call function with their options and controls, mesh I/O,
// welding and the input pipeline that welds and refines, the energy, sample meshes.
//
//   cubist::MeshFile mesh = cubist::read_mesh("bunny.obj");
//   cubist::StylizeOptions options;
//   options.lambda = 0.2;
//   cubist::StylizeResult result = cubist::stylize_mesh(mesh.V, mesh.F, options);
//   cubist::write_mesh("bunny_cubic.obj", mesh, result.U);
//
// stylize_mesh (mesh_stylizer.h) runs what `cubist stylize` runs on a file: welded, refined
// where coarse; stylize (stylizer.h) solves the triangles exactly as they are given.
#pragma once

#include "cubist/control_files.h"
#include "cubist/energy.h"
#include "cubist/error.h"
#include "cubist/iteration_fields.h"
#include "cubist/lambda_field.h"
#include "cubist/mesh.h"
#include "cubist/mesh_io.h"
#include "cubist/mesh_stylizer.h"
#include "cubist/options.h"
#include "cubist/sample_meshes.h"
#include "cubist/style.h"
#include "cubist/stylizer.h"
#include "cubist/subdivide.h"
#include "cubist/version.h"
#include "cubist/weld.h"
