; A rover drives between waypoints, spending the energy of the path from its
; battery, recharges in the sun, and picks up rock samples.  Its logs are
; faulty in a real way: the rover also tried steps that were not applicable
; (a drive with too little battery for the path, a sample where there is no
; rock), and those steps were logged with nothing changed.  The planner sees
; this true domain, with its preconditions.
(define (domain rover)
  (:requirements :strips :typing :numeric-fluents)
  (:types rover waypoint - object)
  (:predicates
    (at ?r - rover ?w - waypoint)
    (path ?from ?to - waypoint)
    (sunny ?w - waypoint)
    (rock ?w - waypoint)
    (sampled ?r - rover ?w - waypoint))
  (:functions
    (battery ?r - rover)
    (energy ?from ?to - waypoint))

  (:action drive
    :parameters (?r - rover ?from ?to - waypoint)
    :precondition (and (at ?r ?from) (path ?from ?to)
                       (>= (battery ?r) (energy ?from ?to)))
    :effect (and (not (at ?r ?from)) (at ?r ?to)
                 (decrease (battery ?r) (energy ?from ?to))))

  (:action recharge
    :parameters (?r - rover ?w - waypoint)
    :precondition (and (at ?r ?w) (sunny ?w) (<= (battery ?r) 5))
    :effect (increase (battery ?r) 4))

  (:action sample
    :parameters (?r - rover ?w - waypoint)
    :precondition (and (at ?r ?w) (rock ?w))
    :effect (and (not (rock ?w)) (sampled ?r ?w))))
