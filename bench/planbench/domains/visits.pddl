; A robot walks through rooms laid out on a grid, one move per compass
; direction.  Each move marks the room entered as visited (an add that is
; already true when the robot comes back) and sets the robot's heading to the
; direction's number (a set to the value it already has when it walks on
; straight).  The goals ask for rooms visited and a room to end in.
(define (domain visits)
  (:requirements :strips :typing :numeric-fluents)
  (:types robot room - object)
  (:predicates
    (at ?r - robot ?x - room)
    (north ?from ?to - room)
    (east ?from ?to - room)
    (south ?from ?to - room)
    (west ?from ?to - room)
    (visited ?x - room))
  (:functions
    (heading ?r - robot))

  (:action go_north
    :parameters (?r - robot ?from ?to - room)
    :precondition (and (at ?r ?from) (north ?from ?to))
    :effect (and (not (at ?r ?from)) (at ?r ?to) (visited ?to) (assign (heading ?r) 0)))

  (:action go_east
    :parameters (?r - robot ?from ?to - room)
    :precondition (and (at ?r ?from) (east ?from ?to))
    :effect (and (not (at ?r ?from)) (at ?r ?to) (visited ?to) (assign (heading ?r) 90)))

  (:action go_south
    :parameters (?r - robot ?from ?to - room)
    :precondition (and (at ?r ?from) (south ?from ?to))
    :effect (and (not (at ?r ?from)) (at ?r ?to) (visited ?to) (assign (heading ?r) 180)))

  (:action go_west
    :parameters (?r - robot ?from ?to - room)
    :precondition (and (at ?r ?from) (west ?from ?to))
    :effect (and (not (at ?r ?from)) (at ?r ?to) (visited ?to) (assign (heading ?r) 270))))
