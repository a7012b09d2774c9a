"""``O.interactions`` with SphereContactLoop's particle contacts in it, asked for on demand (issue 22).

SphereContactLoop (cpp/SphereContactLoop.hpp) keeps the contacts between particles in flat arrays,
not in YADE's interaction container. :func:`install` makes Python's reads find them there anyway:
``O.interactions`` returns a :class:`SyncedInteractions`, which asks the loop to put into the
container what a call reads (``SphereContactLoop.syncInteractions``: the pair of ``has(i, j)`` and
``[i, j]``, the body's contacts of ``withBody(i)``, all of them for iteration, ``len``, ``countReal``
and the rest) and then calls the container. ``Body.intrs()`` asks for the body's contacts;
``O.save``/``O.saveTmp`` for all, so that a saved scene holds every contact as an interaction (it
continues on the loop, or on the generic path).

The contacts so put in are ordinary interactions (ScGeom + ElastoPlasticAdhesivePhys, the state after
the last step) until the next step takes them out; reading changes no trajectory. Erasing one ends
the contact (its history kept, as on the generic path); other changes to it are not taken back. Without
a SphereContactLoop every call goes straight to the container.

The loop installs this when it starts (if ``yade_ext`` is importable); ``engines.standard_engines``
does too. Installing twice is harmless.
"""

_ORIGINAL = {}


def _sync(id1=-1, id2=-1):
    from yade.wrapper import SphereContactLoop
    SphereContactLoop.syncInteractions(int(id1), int(id2))  # int(): numpy's integers too


class SyncedInteractions:
    """The interaction container of ``O.interactions``; each call first has SphereContactLoop put in
    the particle contacts it reads. Everything not listed here goes to the container after all
    contacts are put in."""
    __slots__ = ("_container",)

    def __init__(self, container):
        self._container = container

    # calls that read one pair or one body's contacts
    def has(self, id1, id2, *args):
        _sync(id1, id2)
        return self._container.has(id1, id2, *args)

    def erase(self, id1, id2):
        _sync(id1, id2)
        return self._container.erase(id1, id2)

    def withBody(self, id):
        _sync(id)
        return self._container.withBody(id)

    def withBodyAll(self, id):
        _sync(id)
        return self._container.withBodyAll(id)

    def __getitem__(self, key):
        if isinstance(key, tuple) and len(key) == 2:
            _sync(*key)
        else:  # an index into the container's list
            _sync()
        return self._container[key]

    # calls that read them all
    def __iter__(self):
        _sync()
        return iter(self._container)

    def __len__(self):
        _sync()
        return len(self._container)

    def __getattr__(self, name):
        _sync()
        return getattr(self._container, name)

    def __repr__(self):
        return f"<SyncedInteractions of {self._container!r}>"


def install():
    """Make ``O.interactions``, ``Body.intrs()``, ``O.save`` and ``O.saveTmp`` ask SphereContactLoop for
    the particle contacts they read (once per process)."""
    import yade.wrapper as w
    if _ORIGINAL:
        return
    interactions = w.Omega.__dict__["interactions"]
    intrs = w.Body.__dict__["intrs"]
    save, save_tmp = w.Omega.__dict__["save"], w.Omega.__dict__["saveTmp"]
    _ORIGINAL.update(interactions=interactions, intrs=intrs, save=save, saveTmp=save_tmp)

    def synced_interactions(omega):
        return SyncedInteractions(interactions.__get__(omega))

    def synced_intrs(body):
        _sync(body.id)
        return intrs(body)

    def synced_save(omega, *args, **kw):
        _sync()
        return save(omega, *args, **kw)

    def synced_save_tmp(omega, *args, **kw):
        _sync()
        return save_tmp(omega, *args, **kw)

    synced_intrs.__doc__ = intrs.__doc__
    synced_save.__doc__ = save.__doc__
    synced_save_tmp.__doc__ = save_tmp.__doc__
    w.Omega.interactions = property(synced_interactions, doc=interactions.__doc__)
    w.Body.intrs = synced_intrs
    w.Omega.save = synced_save
    w.Omega.saveTmp = synced_save_tmp


def unsynced_interactions():
    """The interaction container itself, without asking SphereContactLoop for anything (what it holds
    now, in its order)."""
    from yade import O
    return _ORIGINAL["interactions"].__get__(O) if _ORIGINAL else O.interactions

