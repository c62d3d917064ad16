"""Status words shared by the trailer and the suitcase: how a simulation run or an episode ended.

``simulate`` / ``simulate_batch`` (trailer), ``simulate_suitcase`` and the envs'
``info["termination_cause"]`` use one word per meaning:

============== ==========================================================================
word           meaning
============== ==========================================================================
ok             the run reached its end time (envs: "" while an episode goes on)
rolled_over    the vehicle fell over sideways (trailer: |phi| past the roll limit;
               suitcase: its centre of mass passed the tipping plane of the support wheel)
pitched_over   trailer only: |theta| past the pitch limit
jackknifed     trailer only: |psi| past the yaw limit
diverged       a non-finite (or, suitcase, physically impossible) state
stopped        trailer only: the towing speed reached zero
hitch_overtravel trailer only: |u| past the hitch travel limit
event_overflow suitcase only: more events in one step than the event buffer holds
============== ==========================================================================

The suitcase's former words ``"overturned"`` (``simulate_suitcase``) and ``"tipped_over"``
(``SuitcaseSpeed-v0``'s termination cause) keep working: a :class:`Status` compares equal to its
old aliases (``res.status == "overturned"`` is still true), while ``str(status)`` and its hash are
the canonical word.
"""

from __future__ import annotations

__all__ = ["ALIASES", "Status", "status"]

#: former word -> canonical word
ALIASES = {"overturned": "rolled_over", "tipped_over": "rolled_over"}


class Status(str):
    """A status word (a ``str``) that is also equal to the former words of its meaning (``ALIASES``)."""

    __slots__ = ()

    def __new__(cls, word: str):
        return super().__new__(cls, ALIASES.get(word, word))

    def __eq__(self, other):
        if isinstance(other, str):
            return str.__eq__(str(self), ALIASES.get(str(other), str(other)))
        return NotImplemented

    def __ne__(self, other):
        result = self.__eq__(other)
        return result if result is NotImplemented else not result

    __hash__ = str.__hash__

    def __repr__(self) -> str:
        return repr(str(self))

    def __reduce__(self):
        return (Status, (str(self),))


def status(word: str) -> Status:
    """The canonical :class:`Status` of ``word`` (a current or a former word)."""
    return Status(word)
