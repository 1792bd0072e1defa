; Robots move on a grid of cells, one step to an adjacent free cell at a
; time, each step costing one unit of battery; a robot recharges to its
; capacity on a charger cell.  Walls are cells that are never free, and a
; robot's own cell is not free while it stands there.
(define (domain gridbot)
  (:requirements :strips :typing :numeric-fluents)
  (:types robot cell - object)
  (:predicates
    (at ?r - robot ?c - cell)
    (adjacent ?a ?b - cell)
    (free ?c - cell)
    (charger ?c - cell))
  (:functions
    (battery ?r - robot)
    (capacity ?r - robot))

  (:action move
    :parameters (?r - robot ?from ?to - cell)
    :precondition (and (at ?r ?from) (adjacent ?from ?to) (free ?to)
                       (>= (battery ?r) 1))
    :effect (and (not (at ?r ?from)) (at ?r ?to)
                 (not (free ?to)) (free ?from)
                 (decrease (battery ?r) 1)))

  (:action recharge
    :parameters (?r - robot ?c - cell)
    :precondition (and (at ?r ?c) (charger ?c) (< (battery ?r) (capacity ?r)))
    :effect (assign (battery ?r) (capacity ?r))))
