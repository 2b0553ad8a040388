/** Resolves a MESH argument (a builtin id or a mesh file path) to a core Mesh, with CLI-friendly errors. */
import type { Mesh } from '../core/types';
import { MeshFileError } from '../mesh/errors';
import { BUILTIN_MESHES, isBuiltinMeshId, loadBuiltinMesh, loadMeshFile } from '../mesh/node';
import { CliError } from './errors';

export const BUILTIN_IDS = Object.keys(BUILTIN_MESHES);

export async function loadMeshArg(arg: string): Promise<Mesh> {
  try {
    return isBuiltinMeshId(arg) ? await loadBuiltinMesh(arg) : await loadMeshFile(arg);
  } catch (e) {
    if (e instanceof MeshFileError) {
      if (e.kind === 'io' && !/[./\\]/.test(arg)) {
        throw new CliError(`${e.message} (builtin meshes: ${BUILTIN_IDS.join(', ')})`);
      }
      throw new CliError(e.message);
    }
    throw e;
  }
}

export function triangleCount(mesh: Mesh): number {
  return mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
}
