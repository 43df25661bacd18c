"""The bridge to Chipmunk, pymunk's C library, for compiled (numba) code.

The physics-step loops (``envs.jumper.kernel``, ``envs.ankle.kernel``) call Chipmunk's C
functions directly instead of going through pymunk's Python objects: from Python the glue cost
more than the physics (~20 us per step against ~9 us of muscle and solver work for the
four-segment jumper; scripts/bench_jump.py).

* Each function is declared to numba as an external symbol (:func:`_external`); :func:`bind`
  registers the symbols' addresses with LLVM and checks the calling convention, once, before
  the first simulator is built (nothing is done at import).
* Pointers are passed as 64-bit integers; a ``cpVect`` argument by value as its two doubles,
  which is how the x86-64 System V and AArch64 calling conventions pass a struct of two
  doubles (two floating-point registers).  :func:`bind` verifies that on a scratch body.
* :class:`BodyBatch` reads every body's state with one call of pymunk's batch iterator into
  a float array that numpy (and the kernel) view in place.
"""

from __future__ import annotations

import functools

import numpy as np
import pymunk
import pymunk.batch
from numba import carray, njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from pymunk._chipmunk_cffi import ffi, lib

if ffi.sizeof("void *") != 8:  # the declarations below pass pointers as 64-bit ints
    raise ImportError("envs.ground.chipmunk needs a 64-bit platform")

_U64, _F64 = types.uint64, types.float64
# Columns of a body record (one row per body), the order pymunk.batch reads them in
# (angle, position, velocity, angular velocity; pymunk.batch.get_body_layout).
ANGLE, X, Y, VX, VY, OMEGA = range(6)
N_BODY_COLUMNS = 6
_FUNCTIONS = {  # Chipmunk function -> argument types (all return void)
    "cpSpaceStep": (_U64, _F64),
    "cpSpaceEachBody": (_U64, _U64, _U64),
    "cpBodySetTorque": (_U64, _F64),
    "cpBodySetPosition": (_U64, _F64, _F64),
    "cpBodySetVelocity": (_U64, _F64, _F64),
    "cpBodySetAngle": (_U64, _F64),
    "cpBodySetAngularVelocity": (_U64, _F64),
}


def _symbol(name: str) -> str:
    return f"jumpenv_{name}"  # a private symbol name, so numba can cache the calling code


def _external(name: str) -> types.ExternalFunction:
    """Chipmunk's ``name`` declared for numba; callable once :func:`bind` has run."""
    return types.ExternalFunction(_symbol(name), types.void(*_FUNCTIONS[name]))


cp_space_step = _external("cpSpaceStep")
cp_space_each_body = _external("cpSpaceEachBody")
cp_body_set_torque = _external("cpBodySetTorque")
cp_body_set_position = _external("cpBodySetPosition")
cp_body_set_velocity = _external("cpBodySetVelocity")
cp_body_set_angle = _external("cpBodySetAngle")
cp_body_set_angular_velocity = _external("cpBodySetAngularVelocity")

_BATCH_ITERATOR = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
_STATE_FIELDS = (
    pymunk.batch.BodyFields.ANGLE
    | pymunk.batch.BodyFields.POSITION
    | pymunk.batch.BodyFields.VELOCITY
    | pymunk.batch.BodyFields.ANGULAR_VELOCITY
)  # the body record layout of envs.jumper.layout (ANGLE, X, Y, VX, VY, OMEGA)


def address(cdata) -> int:
    """The address of a cffi pointer as an int."""
    return int(ffi.cast("uintptr_t", cdata))


@njit(cache=True)
def set_body_state(cbody, x, y, vx, vy):
    """Position and velocity of a Chipmunk body (its address)."""
    cp_body_set_position(cbody, x, y)
    cp_body_set_velocity(cbody, vx, vy)


@functools.cache
def bind() -> None:
    """Register Chipmunk's functions with LLVM and check the by-value ``cpVect`` convention."""
    import llvmlite.binding as llvm

    for name in _FUNCTIONS:
        llvm.add_symbol(_symbol(name), address(ffi.addressof(lib, name)))
    body = pymunk.Body(1.0, 1.0)
    set_body_state(address(body._body), 1.25, -2.5, 3.75, -5.0)
    if tuple(body.position) != (1.25, -2.5) or tuple(body.velocity) != (3.75, -5.0):
        raise RuntimeError(
            "calling Chipmunk's cpBodySetPosition with a cpVect as two doubles does not work "
            f"on this platform (got {tuple(body.position)}, {tuple(body.velocity)})"
        )


def chipmunk_dtype(n_bodies: int) -> np.dtype:
    """The record of the Chipmunk addresses a kernel calls into, for ``n_bodies`` bodies."""
    return np.dtype(
        [
            ("space", np.uint64),  # cpSpace *
            ("bodies", np.uint64, (n_bodies,)),  # cpBody * of the moving bodies, in order
            ("batch_iterator", np.uint64),  # pymunk's batched body iterator (a C function)
            ("batch_data", np.uint64),  # its pmBatchedData *
        ],
        align=True,
    )


def handles(space: pymunk.Space, bodies: list[pymunk.Body], batch: BodyBatch) -> np.ndarray:
    """The :func:`chipmunk_dtype` record of a Space, its moving bodies and a batch reader."""
    h = np.zeros(1, dtype=chipmunk_dtype(len(bodies)))
    h["space"] = address(space._space)
    h["bodies"][0] = [address(b._body) for b in bodies]
    h["batch_iterator"] = address(_BATCH_ITERATOR)
    h["batch_data"] = batch.data_address
    return h


class BodyBatch:
    """Every body's (angle, x, y, vx, vy, angular velocity), read with one Chipmunk call.

    pymunk.batch.get_space_bodies without its per-call allocations: the batch record and a
    numpy view of its float array are made once, and made again by :meth:`fill` if pymunk
    grew the array (the static body joins the iteration once the toe pin holds it, after
    the moving bodies).  The body count changes only in Python (reset,
    lift-off), so the views the kernel is handed on each call stay valid during the call.

    Attributes:
        count: (1,) int32 view of the number of floats filled (the kernel zeroes it).
        values: (n, 6) float64 view of the filled records; the first ``n_bodies`` rows are the
            moving bodies in the order they were added.
    """

    def __init__(self, space: pymunk.Space, n_bodies: int) -> None:
        self.n_bodies = n_bodies
        self._cspace = space._space
        self._buffer = pymunk.batch.Buffer()
        data = ffi.new("pmBatchedData *")
        data.fields = _STATE_FIELDS.value
        data.floatArray = self._buffer._float_arr
        data.intArray = self._buffer._int_arr
        self._data = data
        self.data_address = address(data)
        self._array = self._buffer._float_arr  # pmFloatArray {int num; int max; double *arr}
        self.count = np.frombuffer(ffi.buffer(self._array, 4), dtype=np.int32)
        self._count_address = self.count.ctypes.data
        self._pointer = None
        self.values = np.zeros((0, N_BODY_COLUMNS))  # viewed by the first fill
        self.fill()

    def fill(self) -> np.ndarray:
        """Read the bodies now; returns :attr:`values`."""
        self._array.num = 0
        lib.cpSpaceEachBody(self._cspace, _BATCH_ITERATOR, self._data)
        n = int(self._array.num)
        if n < self.n_bodies * N_BODY_COLUMNS:
            raise RuntimeError(f"pymunk's batch read {n} floats for {self.n_bodies} bodies")
        if self._array.arr != self._pointer or n != self.values.size:
            self._pointer = self._array.arr
            raw = ffi.buffer(self._array.arr, 8 * n)
            self.values = np.frombuffer(raw, dtype=np.float64).reshape(-1, N_BODY_COLUMNS)
            self._addresses = (self.values.ctypes.data, n // N_BODY_COLUMNS, self._count_address)
        return self.values

    def addresses(self) -> tuple[int, int, int]:
        """(address of :attr:`values`, its rows, address of :attr:`count`), for
        :func:`batch_view`; valid until the next :meth:`fill` in Python (which remakes them
        only when pymunk moved the array)."""
        return self._addresses


@intrinsic
def _void_pointer(typingctx, address):
    """An integer address as a ``void *`` (for :func:`batch_view`)."""
    sig = types.voidptr(address)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return sig, codegen


@njit(cache=True)
def batch_view(values_address, n_rows, count_address):
    """The (n_rows, 6) body records and the (1,) fill counter of a :class:`BodyBatch`, viewed
    in compiled code from their addresses (:meth:`BodyBatch.addresses`): how a kernel over many
    simulators reaches each one's batch, whose memory pymunk owns."""
    values = carray(_void_pointer(values_address), (n_rows, N_BODY_COLUMNS), np.float64)
    count = carray(_void_pointer(count_address), (1,), np.int32)
    return values, count


@njit(cache=True)
def lower_bodies(cbodies, batch, dy):
    """Move every body of ``cbodies`` (addresses) down by ``-dy`` (``dy`` < 0 lowers), in
    Chipmunk and in the batch records read after the step.

    In flight pymunk moves the positions with the start-of-step velocity, so its flight rises
    g dt^2 / 2 per step above the exact ballistic motion, uniformly (no joint notices):
    the kernels lower every body by that much after each flight step."""
    for i in range(cbodies.shape[0]):
        batch[i, Y] += dy
        cp_body_set_position(cbodies[i], batch[i, X], batch[i, Y])


@njit(cache=True)
def prime_solver(chip, saved, torques, dt, n_steps):
    """``n_steps`` steps under constant body torques, each undone: the bodies go back to
    ``saved`` (n, 6) body records; only the joints' warm-start impulses change.

    pymunk warm-starts each step from the previous step's impulses and new joints start from
    zero, so the first steps of a static hold under-load them; this converges them."""
    c = chip[0]
    for _ in range(n_steps):
        for i in range(saved.shape[0]):
            cp_body_set_torque(c.bodies[i], torques[i])
        cp_space_step(c.space, dt)
        for i in range(saved.shape[0]):
            cp_body_set_position(c.bodies[i], saved[i, X], saved[i, Y])
            cp_body_set_velocity(c.bodies[i], saved[i, VX], saved[i, VY])
            cp_body_set_angle(c.bodies[i], saved[i, ANGLE])
            cp_body_set_angular_velocity(c.bodies[i], saved[i, OMEGA])
